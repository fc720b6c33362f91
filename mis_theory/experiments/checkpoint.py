"""Atomic per-run checkpoints and the resume guard.

Layout of an experiment directory ``DIR``::

    DIR/checkpoints/manifest.json      {"config_hash": ..., "config": {...}}
    DIR/checkpoints/<agent>-<run>.npz  one finished run (arms, payoffs, extras, wall time)

A checkpoint is written to a temporary file in the same directory, flushed, fsync'ed and moved
into place with :func:`os.replace`, which is atomic on POSIX and Windows: a reader (or a
resumed experiment) sees either no file or a complete one, never a torn write. Resuming with a
configuration whose hash differs from the manifest's raises :class:`CheckpointMismatchError`
instead of silently mixing runs of two experiments.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CheckpointMismatchError",
    "CorruptCheckpointError",
    "RunRecord",
    "checkpoint_dir",
    "checkpoint_path",
    "prepare_checkpoint_dir",
    "save_record",
    "load_record",
    "atomic_write_bytes",
    "atomic_write_text",
]

_NAME_RE = re.compile(r"^[A-Za-z0-9_.+]+$")


class CheckpointMismatchError(ValueError):
    """The checkpoints in an output directory belong to a different experiment configuration.

    Examples
    --------
    >>> import tempfile
    >>> out = tempfile.mkdtemp()
    >>> _ = prepare_checkpoint_dir(out, "config-A", {"horizon": 3})
    >>> try:
    ...     prepare_checkpoint_dir(out, "config-B", {"horizon": 4})
    ... except CheckpointMismatchError:
    ...     print("refused: the directory holds another experiment")
    refused: the directory holds another experiment
    """


class CorruptCheckpointError(CheckpointMismatchError):
    """A checkpoint (or the manifest) cannot be read: truncated, not a zip/npz, wrong content.

    The message names the file. The run is refused rather than silently recomputed: delete the
    file named to recompute that run (a checkpoint is written atomically, so corruption means
    the disk or someone else changed it).

    Examples
    --------
    >>> issubclass(CorruptCheckpointError, CheckpointMismatchError)
    True
    """

    def __init__(self, path: str | os.PathLike[str], reason: str) -> None:
        self.path = Path(path)
        super().__init__(
            f"checkpoint {self.path} is corrupt ({reason}); refusing to resume from it: delete "
            f"{self.path} to recompute that run, or use another output directory"
        )


@dataclass(frozen=True)
class RunRecord:
    """The compact outcome of one ``(agent, run)``: what a worker sends back.

    Attributes
    ----------
    agent, run
        Identity of the run.
    arms : ndarray of int64, shape (T,)
        Index of the arm pulled at iterations ``t = 0, ..., T - 1``.
    mu : ndarray of float64, shape (T,), or None
        Exact mean payoff of the arm played at each step, for problems whose arm set changes
        over time; ``None`` for a fixed arm set (the parent then uses ``arm_means[arms]``).
    payoffs : ndarray of float64, shape (T,)
        Observed payoffs (used for plots only; regret never uses them).
    wall_time_s : float
        Seconds spent inside the agent/environment loop (excludes queueing and pickling).
    extras : dict of str to ndarray
        Per-step diagnostics exposed by the agent (for instance ``beta`` of OPTIMIST).

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.experiments.checkpoint import RunRecord
    >>> rec = RunRecord("ucb1", 0, arms=np.array([0, 1, 1]), mu=None, payoffs=np.array([0.2, 0.9, 0.8]), wall_time_s=0.01)
    >>> out = tempfile.mkdtemp()
    >>> rec.agent, rec.run, rec.arms.tolist()
    ('ucb1', 0, [0, 1, 1])
    """

    agent: str
    run: int
    arms: np.ndarray
    mu: np.ndarray | None
    payoffs: np.ndarray
    wall_time_s: float
    extras: dict[str, np.ndarray] = field(default_factory=dict)


def checkpoint_dir(out_dir: str | os.PathLike[str]) -> Path:
    """``out_dir / "checkpoints"``.

    Examples
    --------
    >>> checkpoint_dir("runs/lqg").as_posix()
    'runs/lqg/checkpoints'
    """
    return Path(out_dir) / "checkpoints"


def _check_agent_name(agent: str) -> str:
    if not isinstance(agent, str) or not _NAME_RE.match(agent):
        raise ValueError(
            f"agent name {agent!r} cannot be used in a checkpoint file name; "
            "use letters, digits, '_', '.', '+' only"
        )
    return agent


def checkpoint_path(out_dir: str | os.PathLike[str], agent: str, run: int) -> Path:
    """Path of the checkpoint of ``(agent, run)``: ``DIR/checkpoints/<agent>-<run>.npz``.

    Examples
    --------
    >>> checkpoint_path("runs/lqg", "optimist", 3).as_posix()
    'runs/lqg/checkpoints/optimist-3.npz'
    """
    return checkpoint_dir(out_dir) / f"{_check_agent_name(agent)}-{int(run)}.npz"


_UMASK: int | None = None


def _file_mode() -> int:
    """``0o666`` less the process umask: the mode ``open(path, "w")`` would give a new file.

    The umask is read once, from ``/proc/self/status`` where Linux has it (no change to the
    process state), else by setting and restoring it.
    """
    global _UMASK
    if _UMASK is None:
        mask = None
        try:
            with open("/proc/self/status", encoding="ascii") as fh:
                for line in fh:
                    if line.startswith("Umask:"):
                        mask = int(line.split()[1], 8)
                        break
        except (OSError, ValueError):
            mask = None
        if mask is None:
            mask = os.umask(0o022)
            os.umask(mask)
        _UMASK = mask
    return 0o666 & ~_UMASK


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder + os.replace).

    The file gets the mode of an ordinary new file (``0o666`` less the umask; the temporary
    file of :func:`tempfile.mkstemp` alone would leave it readable by its owner only).

    Examples
    --------
    >>> import tempfile, pathlib, stat
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "figure.png"
    >>> atomic_write_bytes(path, b"PNG bytes")
    >>> path.read_bytes()
    b'PNG bytes'
    >>> stat.S_IMODE(path.stat().st_mode) == _file_mode()
    True
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        if hasattr(os, "fchmod"):
            os.fchmod(fd, _file_mode())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Atomic text write (UTF-8).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "results.json"
    >>> atomic_write_text(path, '{"ok": true}')
    >>> path.read_text()
    '{"ok": true}'
    """
    atomic_write_bytes(path, text.encode("utf-8"))


def prepare_checkpoint_dir(
    out_dir: str | os.PathLike[str], config_hash: str, config: dict[str, Any]
) -> Path:
    """Create ``DIR/checkpoints`` with its manifest, or check that the existing one matches.

    Raises
    ------
    CheckpointMismatchError
        If ``DIR/checkpoints/manifest.json`` records another configuration hash.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.experiments.checkpoint import RunRecord
    >>> rec = RunRecord("ucb1", 0, arms=np.array([0, 1, 1]), mu=None, payoffs=np.array([0.2, 0.9, 0.8]), wall_time_s=0.01)
    >>> out = tempfile.mkdtemp()
    >>> d = prepare_checkpoint_dir(out, "abc123", {"horizon": 3})
    >>> d.is_dir(), d.name
    (True, 'checkpoints')
    """
    ck = checkpoint_dir(out_dir)
    manifest = ck / "manifest.json"
    if manifest.exists():
        try:
            old = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError) as exc:  # ValueError: bad JSON or UTF-8
            raise CheckpointMismatchError(
                f"cannot read {manifest} ({type(exc).__name__}: {str(exc)[:200]}); delete {ck} "
                "or choose another output directory"
            ) from exc
        if not isinstance(old, dict):
            raise CheckpointMismatchError(
                f"{manifest} is not a checkpoint manifest (a JSON {type(old).__name__}, not an "
                f"object); delete {ck} or choose another output directory"
            )
        if old.get("config_hash") != config_hash:
            raise CheckpointMismatchError(
                f"refusing to resume: {ck} holds checkpoints of configuration "
                f"{old.get('config_hash')!r} (config {json.dumps(old.get('config'), sort_keys=True)}), "
                f"but this experiment has configuration {config_hash!r} "
                f"(config {json.dumps(config, sort_keys=True)}); use another --out directory "
                f"or delete {ck} to start over"
            )
        return ck
    ck.mkdir(parents=True, exist_ok=True)
    atomic_write_text(
        manifest,
        json.dumps({"config_hash": config_hash, "config": config}, indent=2, sort_keys=True),
    )
    return ck


def save_record(out_dir: str | os.PathLike[str], record: RunRecord, config_hash: str) -> Path:
    """Checkpoint one finished run atomically and return its path.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.experiments.checkpoint import RunRecord
    >>> rec = RunRecord("ucb1", 0, arms=np.array([0, 1, 1]), mu=None, payoffs=np.array([0.2, 0.9, 0.8]), wall_time_s=0.01)
    >>> out = tempfile.mkdtemp()
    >>> _ = prepare_checkpoint_dir(out, "abc123", {"horizon": 3})
    >>> save_record(out, rec, "abc123").name
    'ucb1-0.npz'
    >>> load_record(out, "ucb1", 0, "abc123").payoffs.tolist()
    [0.2, 0.9, 0.8]
    """
    import io

    path = checkpoint_path(out_dir, record.agent, record.run)
    arrays: dict[str, np.ndarray] = {
        "arms": np.asarray(record.arms, dtype=np.int64),
        "payoffs": np.asarray(record.payoffs, dtype=np.float64),
        "wall_time_s": np.asarray(record.wall_time_s, dtype=np.float64),
        "config_hash": np.asarray(config_hash),
        "agent": np.asarray(record.agent),
        "run": np.asarray(record.run, dtype=np.int64),
    }
    if record.mu is not None:
        arrays["mu"] = np.asarray(record.mu, dtype=np.float64)
    for key, value in record.extras.items():
        arrays[f"extra__{key}"] = np.asarray(value)
    buf = io.BytesIO()
    savez: Any = np.savez  # numpy's stub reads **arrays as its allow_pickle flag
    savez(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())
    return path


def load_record(
    out_dir: str | os.PathLike[str], agent: str, run: int, config_hash: str
) -> RunRecord | None:
    """Load the checkpoint of ``(agent, run)``; ``None`` when there is none.

    Raises
    ------
    CheckpointMismatchError
        If the file was written by an experiment with another configuration hash.
    CorruptCheckpointError
        If the file cannot be read (truncated, not an npz archive, pickled objects, missing or
        malformed entries, another run's record); the message names the file.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.experiments.checkpoint import RunRecord
    >>> rec = RunRecord("ucb1", 0, arms=np.array([0, 1, 1]), mu=None, payoffs=np.array([0.2, 0.9, 0.8]), wall_time_s=0.01)
    >>> out = tempfile.mkdtemp()
    >>> _ = prepare_checkpoint_dir(out, "abc123", {"horizon": 3})
    >>> _ = save_record(out, rec, "abc123")
    >>> load_record(out, "ucb1", 0, "abc123").arms.tolist()
    [0, 1, 1]
    >>> load_record(out, "ucb1", 1, "abc123") is None
    True
    """
    path = checkpoint_path(out_dir, agent, run)
    if not path.exists():
        return None
    try:
        record, stored = _read_record(path)
    except CheckpointMismatchError:
        raise
    except Exception as exc:  # noqa: BLE001 - BadZipFile, EOFError, pickle refusal, KeyError...
        raise CorruptCheckpointError(path, _describe(exc)) from exc
    if stored != config_hash:
        raise CheckpointMismatchError(
            f"checkpoint {path} has configuration hash {stored!r}, expected {config_hash!r}; "
            "delete it or use another output directory"
        )
    if record.agent != agent or record.run != int(run):
        raise CorruptCheckpointError(
            path, f"it holds run {record.run} of agent {record.agent!r}, not run {run} of {agent!r}"
        )
    return record


def _describe(exc: BaseException) -> str:
    text = str(exc)
    if "allow_pickle" in text or "Object arrays" in text:
        return "it holds pickled Python objects, which are never loaded"
    if isinstance(exc, KeyError):
        return f"the entry {text} is missing"
    return f"{type(exc).__name__}: {text[:200]}" if text else type(exc).__name__


_REQUIRED = ("arms", "payoffs", "wall_time_s", "config_hash", "agent", "run")


def _read_record(path: Path) -> tuple[RunRecord, str]:
    """Read and check one checkpoint file; any failure propagates (the caller names the file)."""
    loaded = np.load(path, allow_pickle=False)
    if not isinstance(loaded, np.lib.npyio.NpzFile):
        raise ValueError("a single .npy array, not an .npz archive")
    with loaded as data:
        missing = [k for k in _REQUIRED if k not in data.files]
        if missing:
            raise ValueError(f"the entries {missing} are missing")
        stored = str(data["config_hash"])
        extras = {
            key[len("extra__") :]: np.array(data[key])
            for key in data.files
            if key.startswith("extra__")
        }
        arms = np.asarray(data["arms"])
        payoffs = np.asarray(data["payoffs"])
        if arms.dtype.kind not in "iu" or arms.ndim != 1:
            raise ValueError(f"arms must be a 1-D integer array, got {arms.dtype} {arms.shape}")
        if payoffs.dtype.kind != "f" or payoffs.shape != arms.shape:
            raise ValueError(
                f"payoffs must be a float array shaped like arms {arms.shape}, got "
                f"{payoffs.dtype} {payoffs.shape}"
            )
        mu = np.array(data["mu"], dtype=np.float64) if "mu" in data.files else None
        if mu is not None and mu.shape != arms.shape:
            raise ValueError(f"mu must be shaped like arms {arms.shape}, got {mu.shape}")
        record = RunRecord(
            agent=str(data["agent"]),
            run=int(data["run"]),
            arms=np.array(arms, dtype=np.int64),
            mu=mu,
            payoffs=np.array(payoffs, dtype=np.float64),
            wall_time_s=float(data["wall_time_s"]),
            extras=extras,
        )
    return record, stored
