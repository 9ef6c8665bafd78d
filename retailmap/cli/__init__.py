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
import logging
import signal
import sys
import typing
from collections.abc import Sequence
from types import FrameType

from .. import __version__
from ..errors import InputError, RetailmapError
from . import (
    atsp_cmd,
    budget,
    catalog_cmd,
    changes_cmd,
    compliance_cmd,
    demo_cmd,
    drpp_cmd,
    evaluate_cmd,
    find_cmd,
    history_cmd,
    maps_cmd,
    plan_cmd,
    process_cmd,
    recognize_cmd,
    serve_cmd,
    shelves_cmd,
    simulate_cmd,
    upload_cmd,
)

budget.loaded()  # after the subcommands' imports: main() right after this is a program run

_MODULES = (
    demo_cmd,
    simulate_cmd,
    maps_cmd,
    shelves_cmd,
    plan_cmd,
    catalog_cmd,
    recognize_cmd,
    process_cmd,
    evaluate_cmd,
    history_cmd,
    changes_cmd,
    find_cmd,
    compliance_cmd,
    atsp_cmd,
    drpp_cmd,
    upload_cmd,
    serve_cmd,
)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (``retailmap plan: error: ... (see --help)``)."""

    def error(self, message: str) -> typing.NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand registered."""
    parser = _Parser(
        prog="retailmap",
        description="Department maps of retail stores from a shelf-scanning robot's runs.",
    )
    parser.add_argument("--version", action="version", version=f"retailmap {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in _MODULES:
        module.register(sub)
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
    parser = build_parser()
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
        return 130
    except Terminated:
        print(f"{name}: terminated", file=sys.stderr)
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


def _quiet_opencv() -> None:
    """Silence OpenCV's logging in this process (the environment variables above cover new processes)."""
    if os.environ.get("OPENCV_LOG_LEVEL", "SILENT").upper() in ("SILENT", "OFF", "0"):
        import cv2

        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
