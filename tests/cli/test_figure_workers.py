"""Forked figure workers (mis_theory.cli._figure_workers) and their use by ``mis-theory lqg``.

The pool is tested with a toy figure set that writes text files (fast, no matplotlib), whose
workers can be told to raise, die or hang; the command is tested end to end (K = 5,
horizon 50): the workers' PNGs decode to the same pixels as the serial path's, a failing
worker's figures are drawn by the main process, ``--no-figures`` and
``MIS_THEORY_FIGURE_WORKERS=0`` fork nothing, and no worker outlives a run (no orphan, no
zombie). These are deterministic checks: no statistical test, so no false-alarm rate.
"""

from __future__ import annotations

import json
import os
import signal
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import mis_theory.cli._figure_workers as fw
from mis_theory.cli import main
from mis_theory.cli._figure_workers import FigureWorkers, partition, worker_count
from mis_theory.experiments import _lqg_figures

TINY = ["--arms", "5", "--horizon", "50", "--runs", "1", "--seed", "1", "--quiet", "--json"]
PARENT = os.getpid()


def _gone(pid: int) -> bool:
    """True when ``pid`` neither runs nor lingers as a zombie (reaped: no /proc entry)."""
    return not Path(f"/proc/{pid}").exists()


def _wait_gone(pid: int, timeout: float = 3.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if _gone(pid):
            return True
        time.sleep(0.01)
    return _gone(pid)


class Toy:
    """A figure set writing ``name.txt``; ``modes[name]`` misbehaves in a worker only."""

    def __init__(
        self,
        out: Path,
        modes: dict[str, str] | None = None,
        warm_s: float = 0.0,
        prepare_s: float = 0.0,
    ):
        self.out = out
        self.modes = modes or {}
        self.warm_s = warm_s
        self.prepare_s = prepare_s
        self.prepared: list[str] = []
        self.drawn_here: list[str] = []  # appended in the main process only

    def warm(self) -> None:
        time.sleep(self.warm_s)

    def cost(self, name: str) -> float:
        return 1.0

    def prepare(self, names: Sequence[str], context: Any) -> None:
        time.sleep(self.prepare_s)
        self.prepared = [f"{n}@{context}" for n in names]

    def draw(self, name: str, job: Any) -> str:
        if os.getpid() != PARENT:
            mode = self.modes.get(name, "ok")
            if mode == "raise":
                raise RuntimeError(f"worker failure drawing {name}")
            if mode == "exit":
                os.kill(os.getpid(), signal.SIGKILL)
            if mode == "hang":
                time.sleep(60)
        else:
            self.drawn_here.append(name)
        prepared = ",".join(p for p in self.prepared if p.startswith(name + "@"))
        path = self.out / f"{name}.txt"
        path.write_text(f"{name}:{job}:{prepared}")
        return str(path)


NAMES = ["a", "b", "c", "d", "e"]


@pytest.fixture(autouse=True)
def single_threaded(monkeypatch):
    """Earlier tests of the suite may leave idle threads behind (loky's executor manager),
    which would send every pool down the serial path; these tests fork on purpose."""
    monkeypatch.setattr(fw.threading, "active_count", lambda: 1)


def test_non_linux_takes_the_serial_path(monkeypatch):
    monkeypatch.setattr(fw.sys, "platform", "darwin")
    assert worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "2"}) == 0
    monkeypatch.setattr(fw.sys, "platform", "linux")
    monkeypatch.delattr(fw.os, "fork")
    assert worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "2"}) == 0


def test_threaded_process_takes_the_serial_path(tmp_path, monkeypatch):
    monkeypatch.setattr(fw.threading, "active_count", lambda: 2)
    monkeypatch.setattr(fw.os, "fork", _no_fork)
    assert worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "2"}) == 0
    toy = Toy(tmp_path)
    pool = FigureWorkers.start(toy, NAMES, workers=2)
    assert pool.workers == [] and list(pool.finish(0)) == NAMES and toy.drawn_here == NAMES


def test_worker_count_and_partition():
    assert worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "0"}) == 0
    assert worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "3"}) == 3
    assert worker_count(2, {"MIS_THEORY_FIGURE_WORKERS": "3"}) == 2  # at most one per figure
    with pytest.raises(ValueError, match="MIS_THEORY_FIGURE_WORKERS must be a non-negative"):
        worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "two"})
    with pytest.raises(ValueError, match="non-negative"):
        worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "-1"})
    groups = partition(NAMES, [1.0, 0.8, 0.0, 1.4, 1.0], 2)
    assert sorted(sum(groups, [])) == NAMES and all(groups)
    loads = [sum([1.0, 0.8, 0.0, 1.4, 1.0][NAMES.index(n)] for n in g) for g in groups]
    assert max(loads) - min(loads) <= 1.0  # LPT: within the largest single cost


def test_workers_draw_everything_and_exit(tmp_path):
    toy = Toy(tmp_path)
    pool = FigureWorkers.start(toy, NAMES, workers=2)
    assert pool.pid is not None and len(pool.workers) == 2
    first = pool.pid
    pool.send_context("ctx")
    paths = pool.finish(7)
    assert list(paths) == NAMES and pool.failures == {}
    assert toy.drawn_here == []  # all in the workers
    for name in NAMES:
        assert Path(paths[name]).read_text() == f"{name}:7:{name}@ctx"  # prepare() ran there
    assert pool.pid is None and _gone(first)


def test_large_job_and_early_submit(tmp_path):
    """A job larger than the pipes (3.2 MB) is written in pieces while the answers come."""
    toy = Toy(tmp_path, warm_s=0.2)  # the workers are still warming when the job is queued
    pool = FigureWorkers.start(toy, NAMES, workers=2)
    job = np.arange(400_000)
    pool.submit(job)  # never blocks
    paths = pool.finish(job)
    assert pool.failures == {} and toy.drawn_here == []
    assert all(Path(paths[n]).read_text() == f"{n}:{job}:" for n in NAMES)


@pytest.mark.parametrize("mode", ["raise", "exit"])
def test_failed_worker_figures_are_drawn_here(tmp_path, mode):
    toy = Toy(tmp_path, {"b": mode})
    pool = FigureWorkers.start(toy, NAMES, workers=2)
    first = pool.pid
    paths = pool.finish(3)
    assert sorted(paths) == sorted(NAMES)
    assert all(Path(p).read_text().startswith(f"{n}:3:") for n, p in paths.items())
    assert "b" in pool.failures and "b" in toy.drawn_here
    if mode == "raise":
        assert "worker failure drawing b" in pool.failures["b"]  # the formatted traceback
        assert toy.drawn_here == ["b"]
    assert first is not None and _wait_gone(first)


def test_unpicklable_job_is_drawn_here(tmp_path):
    toy = Toy(tmp_path)
    pool = FigureWorkers.start(toy, NAMES, workers=2)
    first = pool.pid
    job = lambda: None  # noqa: E731 - pickle refuses a lambda
    paths = pool.finish(job)
    assert sorted(paths) == sorted(NAMES) and toy.drawn_here == NAMES
    assert all("cannot be sent" in reason for reason in pool.failures.values())
    assert first is not None and _gone(first)


def test_hung_worker_times_out_and_is_killed(tmp_path):
    toy = Toy(tmp_path, {"a": "hang"})
    pool = FigureWorkers.start(toy, NAMES, workers=2, timeout=0.5)
    first = pool.pid
    t0 = time.monotonic()
    paths = pool.finish(1)
    assert time.monotonic() - t0 < 5.0
    assert sorted(paths) == sorted(NAMES) and "a" in toy.drawn_here
    assert first is not None and _wait_gone(first)


def test_close_before_finish_kills_and_reaps_every_worker(tmp_path):
    # busy workers (a 60 s prepare): only the kill, not the end of the pipes, stops them
    pool = FigureWorkers.start(Toy(tmp_path, warm_s=0.05, prepare_s=60.0), NAMES, workers=3)
    pool.send_context("ctx")
    first = pool.pid
    deadline = time.monotonic() + 5.0
    while not pool._sibling_pids() and time.monotonic() < deadline:  # siblings forked
        pool.workers[0].pump_in()
        time.sleep(0.01)
    siblings = pool._sibling_pids()
    assert len(siblings) == 2
    time.sleep(0.1)  # every worker inside prepare()
    t0 = time.monotonic()
    pool.close()  # as after an exception or Ctrl-C in the experiment
    assert time.monotonic() - t0 < 2.0  # SIGTERM answered, no SIGKILL fallback needed
    assert first is not None and _gone(first)
    assert all(_gone(pid) for pid in siblings)  # killed and reaped by the first worker
    assert not list(tmp_path.iterdir())  # nothing drawn


def test_serial_pool_without_workers(tmp_path, monkeypatch):
    monkeypatch.setattr(os, "fork", _no_fork)
    toy = Toy(tmp_path)
    pool = FigureWorkers.start(toy, NAMES, workers=0)
    pool.send_context("ctx")
    assert list(pool.finish(2)) == NAMES and toy.drawn_here == NAMES


def _no_fork() -> int:
    raise AssertionError("os.fork must not be called")


# -- the command -------------------------------------------------------------------------------


def _lqg(out: Path, capfd: Any, *extra: str) -> dict[str, Any]:
    status = main(["lqg", "--agents", "optimist,ucb1", *TINY, "--out", str(out), *extra])
    assert status in (0, 1)
    captured = capfd.readouterr().out
    return json.loads(captured)  # one JSON document: the workers wrote nothing to stdout


def _pixels(path: str) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        assert im.format == "PNG"
        return np.asarray(im.convert("RGBA"))


@pytest.fixture
def spy(monkeypatch):
    """The pools the command starts, and the figures drawn in the main process."""
    pools: list[FigureWorkers] = []
    drawn_here: list[str] = []
    start = FigureWorkers.start.__func__  # type: ignore[attr-defined]

    def recording_start(cls, *args, **kwargs):
        pools.append(start(cls, *args, **kwargs))
        return pools[-1]

    draw = _lqg_figures.LQGFigures.draw

    def recording_draw(self, name, job):
        if os.getpid() == PARENT:
            drawn_here.append(name)
        return draw(self, name, job)

    monkeypatch.setattr(FigureWorkers, "start", classmethod(recording_start))
    monkeypatch.setattr(_lqg_figures.LQGFigures, "draw", recording_draw)
    return pools, drawn_here


def test_cli_workers_write_the_serial_figures(tmp_path, monkeypatch, capfd, spy):
    pools, drawn_here = spy
    monkeypatch.setenv("MIS_THEORY_FIGURE_WORKERS", "0")
    serial = _lqg(tmp_path / "serial", capfd)["figures"]
    assert pools[-1].pid is None and drawn_here == list(serial)
    drawn_here.clear()
    monkeypatch.setenv("MIS_THEORY_FIGURE_WORKERS", "2")
    forked = _lqg(tmp_path / "forked", capfd)["figures"]
    pool = pools[-1]
    assert len(pool.workers) == 2 and pool.failures == {} and drawn_here == []
    assert list(forked) == list(serial) == list(_lqg_figures.FIGURES)  # same keys, same order
    for name, path in forked.items():
        assert Path(path).name == Path(serial[name]).name == _lqg_figures.FIGURES[name]
        a, b = _pixels(path), _pixels(serial[name])
        assert a.shape == b.shape and a.shape[0] > 100
        assert np.array_equal(a, b), name


def test_cli_worker_failure_still_writes_every_figure(tmp_path, monkeypatch, capfd, spy):
    """The second worker raises on its first figure; the first one dies (SIGKILL) on its
    first figure, so none of its figures is answered."""
    pools, drawn_here = spy
    draw = _lqg_figures.LQGFigures.draw  # the spy
    seen: list[str] = []  # per process after the fork

    def failing(self, name, job):
        if os.getpid() != PARENT and not seen:
            seen.append(name)
            if os.getppid() == PARENT:  # the first worker (its siblings are its children)
                os.kill(os.getpid(), signal.SIGKILL)
            raise RuntimeError(f"broken worker on {name}")
        return draw(self, name, job)

    monkeypatch.setattr(_lqg_figures.LQGFigures, "draw", failing)
    monkeypatch.setenv("MIS_THEORY_FIGURE_WORKERS", "2")
    figures = _lqg(tmp_path / "out", capfd)["figures"]
    assert list(figures) == list(_lqg_figures.FIGURES)
    for path in figures.values():
        assert _pixels(path).shape[0] > 100
    pool = pools[-1]
    dying, raising = (w.names for w in pool.workers)
    assert set(pool.failures) == {raising[0], *dying}
    assert sorted(drawn_here) == sorted(pool.failures)  # the others came from the worker
    assert f"broken worker on {raising[0]}" in pool.failures[raising[0]]  # its traceback
    assert all("without answering" in pool.failures[n] for n in dying)


def test_cli_no_figures_and_env_zero_fork_nothing(tmp_path, monkeypatch, capfd):
    monkeypatch.setattr(os, "fork", _no_fork)
    monkeypatch.setattr(fw.os, "fork", _no_fork)
    monkeypatch.delenv("MIS_THEORY_FIGURE_WORKERS", raising=False)
    assert _lqg(tmp_path / "none", capfd, "--no-figures")["figures"] == {}
    assert not list((tmp_path / "none").glob("*.png"))
    monkeypatch.setenv("MIS_THEORY_FIGURE_WORKERS", "0")
    figures = _lqg(tmp_path / "serial", capfd)["figures"]
    assert list(figures) == list(_lqg_figures.FIGURES)
    assert all(Path(p).is_file() for p in figures.values())


def test_cli_bad_env_value_is_a_usage_error(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MIS_THEORY_FIGURE_WORKERS", "many")
    status = main(["lqg", "--agents", "ucb1", *TINY, "--out", str(tmp_path / "x")])
    assert status == 2
    assert "MIS_THEORY_FIGURE_WORKERS must be a non-negative integer" in capsys.readouterr().err


def test_cli_interrupted_experiment_leaves_no_worker(tmp_path, monkeypatch, spy):
    pools, _ = spy
    import mis_theory.experiments as experiments

    def interrupted(*args, **kwargs):
        deadline = time.monotonic() + 5.0  # let the first worker fork its sibling
        while not pools[-1]._sibling_pids() and time.monotonic() < deadline:
            pools[-1].workers[0].pump_in()
            time.sleep(0.01)
        raise KeyboardInterrupt

    monkeypatch.setattr(experiments, "run_experiment", interrupted)
    monkeypatch.setenv("MIS_THEORY_FIGURE_WORKERS", "2")
    with pytest.raises(KeyboardInterrupt):
        main(["lqg", "--agents", "optimist,ucb1", *TINY, "--out", str(tmp_path / "x")])
    pool = pools[-1]
    siblings = pool._sibling_pids()
    assert len(siblings) == 1 and pool.pid is None
    assert all(_wait_gone(pid) for pid in siblings)
    assert not list((tmp_path / "x").glob("*.png")) if (tmp_path / "x").exists() else True


def test_placement_puts_the_first_worker_off_the_main_cpu(monkeypatch):
    """One CPU per worker, the main process's own CPU last; none with one CPU."""
    from mis_theory.cli import _figure_workers as fw

    monkeypatch.setattr(fw.os, "sched_getaffinity", lambda pid: {0, 1, 2}, raising=False)
    monkeypatch.setattr(fw, "_current_cpu", lambda: 1)
    assert fw._placement(2) == [{0}, {2}]
    assert fw._placement(4) == [{0}, {2}, {1}, {0}]
    monkeypatch.setattr(fw.os, "sched_getaffinity", lambda pid: {1}, raising=False)
    assert fw._placement(2) is None
    monkeypatch.setattr(fw, "_current_cpu", lambda: None)
    monkeypatch.setattr(fw.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    assert fw._placement(2) is None


def test_current_cpu_is_an_allowed_cpu():
    import os

    from mis_theory.cli import _figure_workers as fw

    cpu = fw._current_cpu()
    if hasattr(os, "sched_getaffinity") and os.path.exists("/proc/self/stat"):
        assert cpu in os.sched_getaffinity(0)
