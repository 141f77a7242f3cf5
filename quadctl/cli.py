"""What the command-line tools (``training/``, ``examples/``, ``benchmarks/``) share: how they
report a user error, and argument types that check values at the door.

A user error is one line on stderr, ``<tool>: error: <what>, <where>; allowed: <what is>``, and
exit status 2; ``--debug`` shows the traceback instead. User errors are every
:class:`~quadctl.errors.QuadctlError` (typed errors carry the value, the file and the allowed
range), a missing or unreadable file, a full disk, and a bad argument (argparse's own errors and
the argument types below, raised as :class:`~quadctl.errors.UsageError`). Anything else is a bug
and keeps its traceback::

    from quadctl.cli import ArgumentParser, command, positive_int

    @command
    def main(argv: list[str] | None = None) -> int:
        p = ArgumentParser(description=__doc__)
        p.add_argument("--trials", type=positive_int, default=20, help="trials per row")
        args = p.parse_args(argv)
        ...
        return 0

    if __name__ == "__main__":
        sys.exit(main())

:class:`ArgumentParser` adds ``--debug`` and refuses an option without help text, so every
option of every tool is documented in its ``--help``.
"""

from __future__ import annotations

import argparse
import errno
import functools
import math
import os
import re
import sys
from collections.abc import Callable
from contextvars import ContextVar
from pathlib import Path
from typing import Any

from quadctl.errors import QuadctlError, UsageError

__all__ = [
    "DEBUG_FLAG",
    "ArgumentParser",
    "command",
    "is_user_error",
    "nonnegative_float",
    "nonnegative_int",
    "one_line",
    "path_or_none",
    "positive_float",
    "positive_int",
    "run_cli",
]

DEBUG_FLAG = "--debug"
#: Exit status of a user error (argparse's own).
USAGE_STATUS = 2
_USER_OS_ERRORS = (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError, FileExistsError)
#: The running tool's name (set by :func:`run_cli`), the default ``prog`` of its parser.
_PROG: ContextVar[str | None] = ContextVar("quadctl_cli_prog", default=None)


class ArgumentParser(argparse.ArgumentParser):
    """argparse's parser with the tools' conventions: the description printed as written,
    ``--debug``, help text required of every option, and errors raised as :class:`UsageError`
    (so :func:`run_cli` prints them as one line) instead of printing the usage and exiting."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        if not args and kwargs.get("prog") is None:
            kwargs["prog"] = _PROG.get()  # the tool's file name, also when a test calls its main
        super().__init__(*args, **kwargs)
        self.add_argument(DEBUG_FLAG, action="store_true", help="on an error, show its traceback, not one line")

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:
        action = super().add_argument(*args, **kwargs)
        if not action.help and action.option_strings:
            raise TypeError(f"option {'/'.join(action.option_strings)} of {self.prog} has no help text")
        return action

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{message} (see {self.prog} --help)")


def is_user_error(exc: BaseException) -> bool:
    """True for the errors a tool reports as one line (see the module docstring)."""
    if isinstance(exc, (QuadctlError, *_USER_OS_ERRORS)):
        return True
    return isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EROFS)


def one_line(exc: BaseException) -> str:
    """The error's message on one line (an OS error as ``<file>: <reason>``)."""
    if isinstance(exc, OSError) and exc.strerror:
        where = f"{exc.filename}: " if exc.filename is not None else ""
        text = f"{where}{exc.strerror}"
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def _prog(main: Callable[..., Any]) -> str:
    file = getattr(main, "__globals__", {}).get("__file__")
    return Path(file).name if file else Path(sys.argv[0]).name


def run_cli(main: Callable[[list[str]], int], argv: list[str] | None = None, prog: str | None = None) -> int:
    """``main(argv)`` (default: ``sys.argv[1:]``); a user error printed as one line on stderr and
    returned as exit status 2 (with ``--debug`` in ``argv``: raised, traceback and all)."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = DEBUG_FLAG in args[: args.index("--")] if "--" in args else DEBUG_FLAG in args
    prog = prog or _prog(main)
    token = _PROG.set(prog)
    try:
        return main(args)
    except Exception as exc:
        if debug or not is_user_error(exc):
            raise
        hint = "" if isinstance(exc, UsageError) else f" (run with {DEBUG_FLAG} for the traceback)"
        print(f"{prog}: error: {one_line(exc)}{hint}", file=sys.stderr)
        return USAGE_STATUS
    finally:
        _PROG.reset(token)


def command(main: Callable[[list[str] | None], int]) -> Callable[[list[str] | None], int]:
    """Decorate a tool's ``main(argv) -> int`` with :func:`run_cli` (``main.__wrapped__`` is the
    undecorated function, which raises)."""

    @functools.wraps(main)
    def wrapper(argv: list[str] | None = None) -> int:
        return run_cli(main, argv, _prog(main))

    return wrapper


# ---------------------------------------------------------------------------------------------- argument types
def _typed(name: str, convert: Callable[[str], Any], ok: Callable[[Any], bool], allowed: str) -> Callable[[str], Any]:
    def parse(text: str) -> Any:
        try:
            value = convert(text)
        except ValueError:
            value = None
        if value is None or not ok(value):
            raise argparse.ArgumentTypeError(f"{text!r} is invalid; allowed: {allowed}")
        return value

    parse.__name__ = name
    return parse


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(text)
    return value


#: An integer >= 1 (``--trials 0`` is refused at the door).
positive_int = _typed("positive_int", int, lambda v: v >= 1, "an integer >= 1")
#: An integer >= 0.
nonnegative_int = _typed("nonnegative_int", int, lambda v: v >= 0, "an integer >= 0")
#: A finite number > 0.
positive_float = _typed("positive_float", _float, lambda v: v > 0, "a finite number > 0")
#: A finite number >= 0.
nonnegative_float = _typed("nonnegative_float", _float, lambda v: v >= 0, "a finite number >= 0")


def int_in(low: int, high: int) -> Callable[[str], int]:
    """An argument type: an integer in [low, high]."""
    return _typed(f"int_in_{low}_{high}", int, lambda v: low <= v <= high, f"an integer in [{low}, {high}]")


#: A name that becomes one file or directory name (a run's, a gait's): letters, digits and
#: ``_ - .``, not starting with ``.`` or ``-`` (so never a path, ``..`` or an option).
plain_name = _typed(
    "plain_name",
    str,
    lambda v: re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", v) is not None,
    "a plain name: letters, digits, '_', '-' and '.', not starting with '.' or '-'",
)


def output_path(text: str) -> Path:
    """A file a tool will write (its directories are created): refused at the door when it is a
    directory or lies under a file or an unwritable directory, so that no finished run is lost
    to a path that could not have been written."""
    p = Path(text)
    if p.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a directory; allowed: a file path (its directory is created)")
    existing = next(a for a in (p.absolute(), *p.absolute().parents) if a.exists())
    if existing != p.absolute() and not existing.is_dir():
        raise argparse.ArgumentTypeError(
            f"{text!r}: {existing} is a file, not a directory; allowed: a file path under directories"
        )
    if not os.access(existing if existing.is_dir() else existing.parent, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(
            f"{text!r}: {existing} is not writable; allowed: a path in a writable directory"
        )
    return p


def path_or_none(text: str) -> Path | None:
    """A path that must exist, or ``none`` (returned as None: skip what it names)."""
    if text == "none":
        return None
    p = Path(text)
    if not p.exists():
        raise argparse.ArgumentTypeError(f"{text!r}: no such file or directory; allowed: an existing path or 'none'")
    return p


def add_ray_argument(p: argparse.ArgumentParser, jobs: str = "the jobs") -> None:
    """``--ray [ADDRESS]``: run ``jobs`` as Ray tasks, on a local instance (no ADDRESS: the value
    ``"local"``) or on the cluster at ADDRESS; for :func:`quadctl.parallel.make_executor`."""
    p.add_argument(
        "--ray",
        nargs="?",
        const="local",
        metavar="ADDRESS",
        help=f"run {jobs} as Ray tasks: on a local instance, or on the cluster at ADDRESS",
    )


def add_workers_argument(p: argparse.ArgumentParser, jobs: str = "the jobs") -> None:
    """``--workers N``: run ``jobs`` on N processes of this machine
    (:class:`quadctl.parallel.ProcessExecutor`); 1, the default, runs them in this process. For
    :func:`quadctl.parallel.make_executor` with ``--ray``, which it excludes."""
    p.add_argument(
        "--workers",
        type=positive_int,
        default=1,
        help=f"run {jobs} on this many processes of this machine (default 1: in this process; not with --ray)",
    )
