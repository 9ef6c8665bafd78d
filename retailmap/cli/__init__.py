"""The ``retailmap`` command line: one subcommand per job.

Each subcommand lives in its own module with ``register(subparsers)``, which adds the parser and sets
``func`` to a function ``(args) -> int``. This module only dispatches and maps library errors to exit codes:
``0`` success, ``1`` a job that could not be done, ``2`` bad input, ``130`` interrupted (Ctrl-C, SIGINT),
``143`` terminated (SIGTERM). Each ends with one line on standard error; OpenCV's and FFmpeg's own logging is
silenced first (a damaged video would otherwise print thousands of decoder lines before it), unless the user
set ``OPENCV_LOG_LEVEL`` / ``OPENCV_FFMPEG_LOGLEVEL`` themselves.
"""

from __future__ import annotations

import os

# before anything imports cv2 (worker processes inherit the environment)
os.environ.setdefault("OPENCV_LOG_LEVEL", "SILENT")
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # AV_LOG_QUIET

import argparse
import importlib
import logging
import signal
import sys
import threading
import typing
from collections.abc import Sequence
from types import FrameType

from .. import __version__
from ..errors import InputError, RetailmapError
from . import budget

budget.loaded()  # main() right after this is a program run (its clock counts from the process start)

#: The subcommands in ``--help`` order: command name -> the module under ``retailmap.cli`` that registers it
#: (``serve_cmd`` registers the service's three: ``serve``, ``token`` and ``store``).
_COMMANDS = {
    "demo": "demo_cmd",
    "simulate": "simulate_cmd",
    "map-info": "maps_cmd",
    "shelves": "shelves_cmd",
    "plan": "plan_cmd",
    "catalog": "catalog_cmd",
    "recognize": "recognize_cmd",
    "process": "process_cmd",
    "evaluate": "evaluate_cmd",
    "history": "history_cmd",
    "changes": "changes_cmd",
    "find": "find_cmd",
    "compliance": "compliance_cmd",
    "atsp": "atsp_cmd",
    "drpp": "drpp_cmd",
    "upload-info": "upload_cmd",
    "serve": "serve_cmd",
    "token": "serve_cmd",
    "store": "serve_cmd",
}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (``retailmap plan: error: ... (see --help)``)."""

    def error(self, message: str) -> typing.NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")


def _named_command(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names: its first word that is not an option (the top level takes no values)."""
    word = next((a for a in argv if not a.startswith("-")), None)
    return word if word in _COMMANDS else None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """Build the argument parser.

    With ``argv`` naming a subcommand only that subcommand's module is imported and registered: each pulls in its
    own stage of the library (SciPy and HiGHS for routing, OpenCV for recognition), and a command should not pay
    for every other's imports. Otherwise (``--help``, no command, a misspelt one) every subcommand is registered.
    """
    parser = _Parser(
        prog="retailmap",
        description="Department maps of retail stores from a shelf-scanning robot's runs.",
    )
    parser.add_argument("--version", action="version", version=f"retailmap {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    named = None if argv is None else _named_command(argv)
    modules = dict.fromkeys(_COMMANDS.values()) if named is None else [_COMMANDS[named]]
    for module in modules:
        importlib.import_module(f"{__name__}.{module}").register(sub)
    return parser


class Terminated(BaseException):
    """Raised in the main thread when the process receives SIGTERM (so ``finally`` blocks and pools clean up)."""


def _on_sigterm(signum: int, frame: FrameType | None) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # a second SIGTERM while cleaning up must not interrupt it
    raise Terminated


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text[:500] + (" ..." if len(text) > 500 else "")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    budget.begin()
    parser = build_parser(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version or a usage error (already printed)
        return exc.code if isinstance(exc.code, int) else 2
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    level = logging.WARNING - 10 * min(int(args.verbose), 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    _quiet_opencv()
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    name = f"retailmap {args.command}"
    try:
        return int(args.func(args))
    except InputError as exc:
        print(f"{name}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except RetailmapError as exc:
        print(f"{name}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        _exit_soon(130, argv is None)
        return 130
    except Terminated:
        print(f"{name}: terminated", file=sys.stderr)
        _exit_soon(143, argv is None)
        return 143
    except MemoryError:
        print(f"{name}: error: out of memory (an input larger than this machine can process?)", file=sys.stderr)
        return 1
    except OSError as exc:  # a file the job writes or reads outside the library's checks
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{name}: error: {where}{exc.strerror or _one_line(exc)}", file=sys.stderr)
        return 1
    finally:
        signal.signal(signal.SIGTERM, previous)


def _exit_soon(code: int, program: bool, grace_s: float = 5.0) -> None:
    """When run as a program, end the process ``grace_s`` after an interruption even if shutdown would hang.

    Interpreter shutdown joins library threads (a process pool's manager thread waiting on a pipe to workers
    that are gone, for instance); a daemon timer guarantees the promised prompt exit. Not when ``main`` was
    called with an explicit ``argv`` (tests, embedding), whose process must live on.
    """
    if not program:
        return
    sys.stderr.flush()
    timer = threading.Timer(grace_s, os._exit, (code,))
    timer.daemon = True
    timer.start()


def _quiet_opencv() -> None:
    """Silence OpenCV's logging in this process (the environment variables above cover new processes)."""
    if os.environ.get("OPENCV_LOG_LEVEL", "SILENT").upper() in ("SILENT", "OFF", "0"):
        import cv2

        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
