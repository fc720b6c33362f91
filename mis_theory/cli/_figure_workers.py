"""Forked worker processes that draw a command's figures while the command computes.

Importing matplotlib costs a few tenths of a second and drawing a figure about as much, all
on one core, after the experiment. On Linux the command forks the workers at its start,
before the heavy imports of the experiment:

1. the first worker imports what drawing needs (:meth:`FigureSet.warm`), then forks its
   siblings, which share those imports copy-on-write (one import for all workers);
2. every worker waits on a pipe. A first message (the *context*, for instance the problem's
   arm means) lets it render the figures that need nothing else (:meth:`FigureSet.prepare`)
   while the main process is still running the experiment;
3. the *job* (the results) arrives; each worker draws and writes its share of the figures
   (:meth:`FigureSet.draw`, atomic writes), sends back the paths or the formatted exception
   of each, and leaves with :func:`os._exit` (the parent's ``atexit`` handlers never run in a
   worker, and a worker never writes to stdout).

The figures are split between the workers by their estimated cost (:meth:`FigureSet.cost`,
longest first, each to the least loaded worker).

Robustness. A figure whose worker died, timed out or raised is drawn by the main process
itself (same file), so the command succeeds whenever the serial path would, and fails with
the serial path's exception otherwise. An exception or Ctrl-C in the main process terminates
the workers and reaps them (:meth:`FigureWorkers.close`; the workers ignore SIGINT, the first
one kills and reaps its siblings on SIGTERM), and a worker whose parent vanished reads
end-of-file and exits.

Where it applies. Only on Linux, with :func:`os.fork`, in a process with a single thread
(forking a threaded process may deadlock the child), and with at least 2 usable cores.
Elsewhere, or with the environment variable ``MIS_THEORY_FIGURE_WORKERS=0``, every figure is
drawn in the main process after the experiment, as before. ``MIS_THEORY_FIGURE_WORKERS=N``
asks for ``N`` workers (default: 2, or fewer with fewer cores or figures).

Placement. Each worker is pinned to one CPU (:func:`_placement`): the first, which imports
matplotlib while the main process starts numba, to a CPU other than the main process's (the
scheduler was seen to leave a forked child on its parent's CPU while the other one idled);
the second to the main process's CPU, which is free once the results are sent.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import select
import signal
import struct
import sys
import threading
import time
import traceback
from collections.abc import Sequence
from types import TracebackType
from typing import Any, Protocol

__all__ = ["ENV_VAR", "FigureSet", "FigureWorkers", "partition", "worker_count"]

#: environment variable: number of figure workers (``0``: draw in the main process)
ENV_VAR = "MIS_THEORY_FIGURE_WORKERS"
#: default number of workers (the project's machines have 2 cores)
DEFAULT_WORKERS = 2
#: seconds the main process waits for the workers' figures once the job is sent
DEFAULT_TIMEOUT_S = 120.0

_HEADER = struct.Struct("<Q")
#: capacity asked for each job pipe (Linux's default limit for a user): a job of this size is
#: written at once, and the main process can go on while the workers read it
_PIPE_SIZE = 1 << 20


class FigureSet(Protocol):
    """The figures of one command, drawn by the workers or by the main process.

    The object is created in the main process before the fork; every worker has its own copy.
    """

    def warm(self) -> None:
        """Import what drawing needs (called once, in the first worker, before its siblings
        are forked)."""

    def cost(self, name: str) -> float:
        """Relative cost of drawing ``name`` once the job is known (for the split)."""

    def prepare(self, names: Sequence[str], context: Any) -> None:
        """Before the job: render what of ``names`` needs only ``context`` (in a worker)."""

    def draw(self, name: str, job: Any) -> str:
        """Write figure ``name`` and return its path (in a worker, or in the main process
        without :meth:`prepare`)."""


def worker_count(n_figures: int, environ: dict[str, str] | None = None) -> int:
    """Number of figure workers to fork for ``n_figures`` figures (0: the serial path).

    ``MIS_THEORY_FIGURE_WORKERS`` (in ``environ``, default :data:`os.environ`) overrides the
    default of :data:`DEFAULT_WORKERS`; the count is at most the number of figures and the
    usable cores, and 0 off Linux, without :func:`os.fork`, or when threads are running.

    Examples
    --------
    >>> worker_count(5, {"MIS_THEORY_FIGURE_WORKERS": "0"})
    0
    >>> worker_count(0, {})
    0
    """
    env = os.environ if environ is None else environ
    raw = env.get(ENV_VAR, "").strip()
    if raw:
        try:
            wanted = int(raw)
        except ValueError:
            wanted = -1
        if wanted < 0:
            raise ValueError(
                f"{ENV_VAR} must be a non-negative integer (0 draws the figures in the main "
                f"process), got {raw!r}"
            )
        cores = wanted
    else:
        wanted = DEFAULT_WORKERS
        try:
            cores = len(os.sched_getaffinity(0))
        except (AttributeError, OSError):
            cores = os.cpu_count() or 1
        if cores < 2:
            return 0  # no second core: a worker would only compete with the experiment
    if not _can_fork():
        return 0
    return max(0, min(wanted, cores, n_figures))


def _can_fork() -> bool:
    """Linux, :func:`os.fork` available, and no other thread (a threaded fork may deadlock)."""
    return (
        sys.platform.startswith("linux") and hasattr(os, "fork") and threading.active_count() == 1
    )


def partition(names: Sequence[str], costs: Sequence[float], n: int) -> list[list[str]]:
    """Split ``names`` into ``n`` groups of about equal total cost (longest first, each to the
    least loaded group; ties to the first). Each group keeps the order of ``names``.

    Examples
    --------
    >>> partition(["a", "b", "c", "d"], [1.0, 1.0, 1.5, 1.0], 2)
    [['c', 'd'], ['a', 'b']]
    >>> partition(["a", "b"], [1.0, 2.0], 1)
    [['a', 'b']]
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if len(costs) != len(names):
        raise ValueError(f"costs must have one value per name ({len(names)}), got {len(costs)}")
    loads = [0.0] * n
    owner: dict[str, int] = {}
    order = sorted(range(len(names)), key=lambda i: (-costs[i], i))
    for i in order:
        g = min(range(n), key=lambda j: (loads[j], j))
        owner[names[i]] = g
        loads[g] += costs[i]
    return [[name for name in names if owner[name] == g] for g in range(n)]


def _frame(obj: object) -> bytes:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    return _HEADER.pack(len(data)) + data


def _read_exact(fd: int, n: int) -> bytes | None:
    """Blocking read of ``n`` bytes (``None`` at end of file)."""
    chunks: list[bytes] = []
    while n:
        chunk = os.read(fd, min(n, 1 << 20))
        if not chunk:
            return None
        chunks.append(chunk)
        n -= len(chunk)
    return b"".join(chunks)


def _recv_blocking(fd: int) -> Any:
    """One message (``None`` at end of file)."""
    head = _read_exact(fd, _HEADER.size)
    if head is None:
        return None
    body = _read_exact(fd, _HEADER.unpack(head)[0])
    return None if body is None else pickle.loads(body)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


class _Worker:
    """The main process's side of one worker: its pipes, outgoing bytes, incoming messages."""

    def __init__(self, names: list[str]) -> None:
        self.names = names
        self.job_r, self.job_w = os.pipe()  # main -> worker
        with contextlib.suppress(AttributeError, OSError):  # room for a whole job (Linux)
            import fcntl

            fcntl.fcntl(self.job_w, fcntl.F_SETPIPE_SZ, _PIPE_SIZE)
        self.reply_r, self.reply_w = os.pipe()  # worker -> main
        self.outbox = bytearray()
        self.inbox = bytearray()
        self.messages: list[Any] = []
        self.eof = False
        self.results: dict[str, tuple[str, str]] | None = None

    def pump_out(self) -> None:
        """Write what the pipe takes now (never blocks); a dead reader drops the rest."""
        while self.outbox and self.job_w >= 0:
            try:
                n = os.write(self.job_w, self.outbox)
            except BlockingIOError:
                return
            except OSError:  # the worker is gone (EPIPE)
                self.outbox.clear()
                return
            del self.outbox[:n]

    def pump_in(self) -> None:
        """Read what is available now (never blocks) and parse complete messages."""
        while not self.eof:
            try:
                chunk = os.read(self.reply_r, 1 << 20)
            except BlockingIOError:
                break
            except OSError:
                chunk = b""
            if not chunk:
                self.eof = True
                break
            self.inbox += chunk
        while len(self.inbox) >= _HEADER.size:
            (size,) = _HEADER.unpack_from(self.inbox)
            if len(self.inbox) < _HEADER.size + size:
                break
            body = bytes(self.inbox[_HEADER.size : _HEADER.size + size])
            del self.inbox[: _HEADER.size + size]
            try:
                message = pickle.loads(body)
            except Exception:  # noqa: BLE001 - a torn message counts as no answer
                self.eof = True
                break
            self.messages.append(message)
            if isinstance(message, tuple) and message and message[0] == "done":
                self.results = message[1]

    def done(self) -> bool:
        return self.results is not None or self.eof


def _current_cpu() -> int | None:
    """The CPU this process runs on now (field 39 of ``/proc/self/stat``), or ``None``."""
    try:
        with open("/proc/self/stat", encoding="ascii") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return int(fields[36])
    except (OSError, ValueError, IndexError):
        return None


def _placement(n_workers: int) -> list[set[int]] | None:
    """One CPU per worker: first the CPUs other than the main process's, then its own.

    The scheduler starts a forked child on its parent's CPU, and on the project's virtual
    machines it was seen to leave it there: the first worker's matplotlib import then ran at
    half speed beside the main process's numba start-up (measured: 1.8 s instead of 0.5 s,
    while the other CPU idled). The first worker (the import, the larger share) goes to
    another CPU; a second worker, idle while the run computes, shares the main process's CPU,
    which is free once the results are sent. ``None`` (no pinning) with fewer than 2 usable
    CPUs or where affinity is not available.
    """
    if not hasattr(os, "sched_getaffinity") or not hasattr(os, "sched_setaffinity"):
        return None
    try:
        allowed = sorted(os.sched_getaffinity(0))
    except OSError:
        return None
    here = _current_cpu()
    if len(allowed) < 2 or here not in allowed:
        return None
    order = [c for c in allowed if c != here] + [here]
    return [{order[i % len(order)]} for i in range(n_workers)]


def _pin(cpus: list[set[int]] | None, index: int) -> None:
    """Restrict this worker to its CPU of :func:`_placement` (nothing on any failure)."""
    if cpus is None or index >= len(cpus):
        return
    with contextlib.suppress(OSError, AttributeError):
        os.sched_setaffinity(0, cpus[index])


class FigureWorkers:
    """Figures drawn by forked workers while the main process computes (see the module).

    Use :meth:`start`, then :meth:`send_context` (optional), :meth:`finish` with the job, and
    :meth:`close` (or a ``with`` block). With no worker (``n = 0``) every call still works
    and :meth:`finish` draws everything in the main process.

    Examples
    --------
    >>> class Squares:
    ...     def warm(self): pass
    ...     def cost(self, name): return 1.0
    ...     def prepare(self, names, context): pass
    ...     def draw(self, name, job):
    ...         return f"{name}: {job * job}"
    >>> with FigureWorkers.start(Squares(), ["a", "b"], workers=0) as pool:
    ...     pool.finish(3)
    {'a': 'a: 9', 'b': 'b: 9'}
    """

    def __init__(
        self, figures: FigureSet, names: Sequence[str], timeout: float = DEFAULT_TIMEOUT_S
    ) -> None:
        self.figures = figures
        self.names = list(names)
        self.timeout = float(timeout)
        self.workers: list[_Worker] = []
        self.pid: int | None = None  # the first worker (the others are its children)
        self.failures: dict[str, str] = {}
        """Figures the main process drew itself, with the reason (for tests and diagnostics)."""
        self._finished = False
        self._reason: str | None = None  # set by submit(): why a missing answer is missing
        self._cpus: list[set[int]] | None = None  # the workers' CPUs (_placement)

    @classmethod
    def start(
        cls,
        figures: FigureSet,
        names: Sequence[str],
        *,
        workers: int | None = None,
        timeout: float = DEFAULT_TIMEOUT_S,
    ) -> FigureWorkers:
        """Fork the workers (``workers``, default :func:`worker_count`) for ``names``.

        A failed fork leaves the serial path (no worker).
        """
        pool = cls(figures, names, timeout)
        if workers is None:
            n = worker_count(len(pool.names))
        else:
            n = min(workers, len(pool.names)) if _can_fork() else 0
        if n <= 0:
            return pool
        groups = partition(pool.names, [figures.cost(x) for x in pool.names], n)
        pool.workers = [_Worker(g) for g in groups if g]
        pool._cpus = _placement(len(pool.workers))
        try:
            pid = os.fork()
        except OSError:
            pool._close_fds()
            pool.workers = []
            return pool
        if pid == 0:  # the first worker: never returns
            pool._run_first_worker()
        pool.pid = pid
        for w in pool.workers:  # the workers' ends stay with the workers only
            os.close(w.job_r)
            os.close(w.reply_w)
            w.job_r = w.reply_w = -1
            os.set_blocking(w.job_w, False)
            os.set_blocking(w.reply_r, False)
        return pool

    # -- main-process side -------------------------------------------------------------------

    def send_context(self, context: Any) -> None:
        """Queue ``context`` for every worker's :meth:`FigureSet.prepare` (never blocks: what
        the pipe does not take now is written by :meth:`finish`)."""
        if not self.workers:
            return
        data = _frame(("context", context))
        for w in self.workers:
            w.outbox += data
            w.pump_out()

    def submit(self, job: Any) -> None:
        """Queue ``job`` for every worker and write what the pipes take now (never blocks);
        the main process may do other work before :meth:`finish`."""
        if self._reason is not None or not self.workers:
            return
        try:
            data = _frame(("job", job))
        except Exception as exc:  # noqa: BLE001 - not picklable: every figure drawn here
            for w in self.workers:
                w.eof = True
            self._reason = f"the job cannot be sent to a worker: {exc!r}"
            return
        for w in self.workers:
            w.outbox += data
            w.pump_out()
        self._reason = "the worker ended without answering (died or timed out)"

    def finish(self, job: Any) -> dict[str, str]:
        """Send ``job`` (unless :meth:`submit` did), collect every figure (drawing the missing
        ones here); name -> path in the order of ``names``."""
        paths: dict[str, str] = {}
        self.submit(job)
        reason = self._reason or ""
        if self.workers:
            self._exchange(time.monotonic() + self.timeout)  # Ctrl-C here: close() kills
        self._finished = True
        if self.workers:
            for w in self.workers:
                for name in w.names:
                    status, value = (w.results or {}).get(name, ("missing", ""))
                    if status == "ok":
                        paths[name] = value
                    elif status == "error":
                        self.failures[name] = value
                    elif w.results is None:
                        self.failures[name] = reason
                    else:
                        self.failures[name] = "the worker did not draw it"
            if any(w.results is None for w in self.workers):
                self._terminate()  # before drawing a timed-out worker's figures here
        for name in self.names:
            if name not in paths:
                paths[name] = self.figures.draw(name, job)
        self.close()
        return {name: paths[name] for name in self.names}

    def _exchange(self, deadline: float) -> None:
        """Write the queued messages and read the answers until all are in or ``deadline``."""
        while True:
            for w in self.workers:
                w.pump_out()
                w.pump_in()
                if w.eof and w.outbox:  # the worker is gone: nothing more will be read
                    w.outbox.clear()
            pending = [w for w in self.workers if not w.done()]
            if not pending:
                return
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return
            readers = [w.reply_r for w in pending]
            writers = [w.job_w for w in pending if w.outbox]
            with contextlib.suppress(InterruptedError):
                select.select(readers, writers, [], min(remaining, 1.0))

    def close(self) -> None:
        """Stop and reap the workers (terminated unless :meth:`finish` has collected them)."""
        if self.pid is None:
            self._close_fds()
            return
        if not self._finished:
            self._terminate()
            return
        self._close_fds()  # a worker still reading sees end of file and leaves
        if not self._reap(time.monotonic() + 2.0):
            self._terminate()

    def _terminate(self) -> None:
        """SIGTERM the first worker (it kills and reaps its siblings), SIGKILL after 1 s."""
        if self.pid is None:
            self._close_fds()
            return
        if self.workers:  # the siblings' pids, if the first worker has sent them
            self.workers[0].pump_in()
        with contextlib.suppress(ProcessLookupError):
            os.kill(self.pid, signal.SIGTERM)
        self._close_fds()
        if self._reap(time.monotonic() + 1.0):
            return
        for pid in [*self._sibling_pids(), self.pid]:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        self._reap(None)

    def _sibling_pids(self) -> list[int]:
        """The pids the first worker reported for its siblings (empty if not yet read)."""
        for message in self.workers[0].messages if self.workers else ():
            if isinstance(message, tuple) and message and message[0] == "siblings":
                return [int(pid) for pid in message[1]]
        return []

    def _reap(self, deadline: float | None) -> bool:
        """``waitpid`` the first worker (blocking if ``deadline`` is None); True once reaped."""
        if self.pid is None:
            return True
        while True:
            try:
                pid, _ = os.waitpid(self.pid, 0 if deadline is None else os.WNOHANG)
            except ChildProcessError:
                pid = self.pid
            except InterruptedError:
                continue
            if pid:
                self.pid = None
                return True
            if deadline is not None and time.monotonic() >= deadline:
                return False
            time.sleep(0.005)

    def _close_fds(self) -> None:
        for w in self.workers:
            for attr in ("job_r", "job_w", "reply_r", "reply_w"):
                fd = getattr(w, attr)
                if fd >= 0:
                    with contextlib.suppress(OSError):
                        os.close(fd)
                    setattr(w, attr, -1)
            if not w.eof:
                w.eof = True

    def __enter__(self) -> FigureWorkers:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # -- worker side (never returns) ----------------------------------------------------------

    def _run_first_worker(self) -> None:
        code = 1
        children: list[int] = []
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the main process's
            _pin(self._cpus, 0)
            mine = self.workers[0]
            for w in self.workers:  # the main process's ends
                os.close(w.job_w)
                os.close(w.reply_r)
                w.job_w = w.reply_r = -1
            warm_error: str | None = None
            try:
                self.figures.warm()
            except Exception:  # noqa: BLE001 - every figure will report it
                warm_error = traceback.format_exc()
            # siblings: forked with SIGTERM blocked, so that the handler always knows them
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM})
            for i, w in enumerate(self.workers[1:], start=1):
                pid = os.fork()
                if pid == 0:
                    _pin(self._cpus, i)
                    signal.signal(signal.SIGTERM, signal.SIG_DFL)
                    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM})
                    for other in self.workers:  # the other workers' ends
                        if other is not w and other.job_r >= 0:
                            os.close(other.job_r)
                            os.close(other.reply_w)
                    self._serve(w, warm_error)  # never returns
                children.append(pid)
                os.close(w.job_r)
                os.close(w.reply_w)
                w.job_r = w.reply_w = -1

            def on_term(signum: int, frame: object) -> None:
                for pid in children:
                    with contextlib.suppress(ProcessLookupError):
                        os.kill(pid, signal.SIGKILL)
                for pid in children:
                    with contextlib.suppress(ChildProcessError):
                        os.waitpid(pid, 0)
                os._exit(1)

            signal.signal(signal.SIGTERM, on_term)
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM})
            with contextlib.suppress(OSError):
                _write_all(mine.reply_w, _frame(("siblings", children)))
            self._serve(mine, warm_error, children)
        except BaseException:  # noqa: BLE001 - a worker never raises into the parent's code
            pass
        finally:
            os._exit(code)

    def _serve(self, mine: _Worker, warm_error: str | None, children: Sequence[int] = ()) -> None:
        """A worker's loop: context, then job; answer, reap ``children``, ``os._exit``."""
        code = 1
        try:
            while True:
                message = _recv_blocking(mine.job_r)
                if message is None:  # the main process is gone or gave up
                    break
                kind, payload = message
                if kind == "context" and warm_error is None:
                    with contextlib.suppress(Exception):  # draw() will redo it, or raise
                        self.figures.prepare(mine.names, payload)
                elif kind == "job":
                    results: dict[str, tuple[str, str]] = {}
                    for name in mine.names:
                        if warm_error is not None:
                            results[name] = ("error", warm_error)
                            continue
                        try:
                            results[name] = ("ok", self.figures.draw(name, payload))
                        except Exception:  # noqa: BLE001 - reported, the main process redraws
                            results[name] = ("error", traceback.format_exc())
                    _write_all(mine.reply_w, _frame(("done", results)))
                    break
            code = 0
        except BaseException:  # noqa: BLE001
            pass
        finally:
            for pid in children:
                with contextlib.suppress(ChildProcessError, InterruptedError):
                    os.waitpid(pid, 0)
            os._exit(code)
