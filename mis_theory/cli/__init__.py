"""The ``mis-theory`` command line.

Each sub-command lives in its own module ``mis_theory.cli.<name>`` exposing
``register(subparsers)``; the parser it adds sets ``func=run`` with ``run(args) -> int``.
Modules are imported only when the command line is built, so ``import mis_theory`` stays cheap.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from mis_theory.cli import _fast_start
from mis_theory.cli.common import CLIError

__all__ = ["main", "console", "build_parser", "SUBCOMMANDS"]

# Order is the order shown in ``mis-theory --help``.
SUBCOMMANDS: tuple[str, ...] = (
    "verify",
    "divergence",
    "bound",
    "lqg_means",
    "lqg",
    "mountain_car",
    "cartpole",
    "reproduce",
    "adaptive",
    "notebooks",
)


# optional packages (not in the core install) -> the extra that provides them
_EXTRAS: dict[str, str] = {
    "matplotlib": "plots",
    "nbformat": "notebooks",
    "nbclient": "notebooks",
    "nbconvert": "notebooks",
    "ipykernel": "notebooks",
    "dask": "dask",
    "distributed": "dask",
}
_EXTRA_HINTS: dict[str, str] = {"plots": " (or pass --no-figures where the command has it)"}


def build_parser() -> argparse.ArgumentParser:
    """The ``mis-theory`` parser, with one sub-parser per module of :data:`SUBCOMMANDS`.

    Examples
    --------
    >>> parser = build_parser()
    >>> args = parser.parse_args(["verify", "--budget", "quick"])
    >>> args.command, args.budget
    ('verify', 'quick')
    """
    from mis_theory import __version__

    parser = argparse.ArgumentParser(
        prog="mis-theory",
        description="OPTIMIST theory in code: divergences, MIS bounds, agents and checked claims.",
    )
    parser.add_argument("--version", action="version", version=f"mis-theory {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f"mis_theory.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"mis_theory.cli.{name}":
                continue  # sub-command not part of this build
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (0 ok, 1 a check failed, 2 a usage error).

    Examples
    --------
    >>> main(["bound", "tau", "--t", "5000", "--kappa", "3", "--json"])
    {"bound": "tau", "params": {"t": 5000, "kappa": 3}, "value": 18}
    0
    >>> main(["bound", "tau", "--t", "0", "--kappa", "3"])
    2
    """
    parser = build_parser()
    try:
        args = parser.parse_args(list(argv) if argv is not None else None)
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return int(exc.code) if isinstance(exc.code, int) else 2
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    if argv is None and args.command in _fast_start.AGENT_COMMANDS:
        _fast_start.preload_cython_blas()  # the console entry point only (issue 12)
    try:
        return int(args.func(args))
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at exit
        except OSError:
            pass
        return 0
    except CLIError as exc:
        print(f"mis-theory {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as exc:  # an optional extra is not installed
        root = (exc.name or "").split(".")[0]
        extra = _EXTRAS.get(root)
        if extra is None:
            raise
        print(
            f"mis-theory {args.command}: error: this needs the optional package {root!r}: "
            f"pip install 'mis-theory[{extra}]'" + _EXTRA_HINTS.get(extra, ""),
            file=sys.stderr,
        )
        return 2
    except (ValueError, TypeError) as exc:
        print(f"mis-theory {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except _USER_LIMIT_ERRORS as exc:  # last line of defence: a message, never a traceback
        print(f"mis-theory {args.command}: error: {_limit_message(exc)}", file=sys.stderr)
        return 2


#: Errors that only extreme input causes; the sub-commands validate first and name the
#: field, this catches what slips through (exit 2 with a one-line message).
_USER_LIMIT_ERRORS = (OverflowError, MemoryError, RecursionError, OSError, UnicodeError)


def _limit_message(exc: BaseException) -> str:
    if isinstance(exc, MemoryError):
        return f"not enough memory for this input ({exc}); use smaller sizes"
    if isinstance(exc, RecursionError):
        return "input nested too deeply"
    if isinstance(exc, OverflowError):
        return f"a value is beyond the float range ({exc}); use smaller magnitudes"
    if isinstance(exc, OSError):
        name = f" {exc.filename!r}" if exc.filename else ""
        return f"cannot access{name}: {exc.strerror or exc}"
    return str(exc)


def console() -> None:
    """The ``mis-theory`` executable: :func:`main` on ``sys.argv``, then a fast exit.

    After the command, the exit handlers run (``atexit``: loky, logging, tempfile finalizers)
    and standard output and error are flushed; then the process ends with :func:`os._exit`
    instead of tearing down every module. With numba and llvmlite loaded that teardown
    (freeing the JIT, the typing registries and the module graph) took 0.4-0.5 s of a 2 s
    ``mis-theory lqg`` run (issue 12); mypy's command line ends the same way. Nothing is lost:
    every output file is written atomically and closed before the command returns.
    ``main`` itself never exits the process, so calling it from Python is unaffected.

    Examples
    --------
    >>> import subprocess, sys
    >>> out = subprocess.run([sys.executable, "-c", "from mis_theory.cli import console; "
    ...                       "import sys; sys.argv = ['mis-theory', '--version']; console()"],
    ...                      capture_output=True, text=True)
    >>> out.returncode, out.stdout.startswith("mis-theory ")
    (0, True)
    """
    import atexit

    status = 1
    try:
        status = main()
    except SystemExit as exc:  # --version from argparse, or a sub-command's sys.exit
        status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(status)
