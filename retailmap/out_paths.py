"""Checks on output paths before a job starts, so that writing results can never destroy the user's data.

A folder output (``RUN_DIR``, ``simulate --out``) is replaced as a whole when the job succeeds, so it must be a
plain folder path that holds none of the job's inputs and is not the working folder; an existing folder is
replaced only when it looks like an earlier output of the same kind (it holds the ``marker`` file) or is empty.
A file output (``--json``, ``--out route.json``, ``--image``) must not name a folder.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from .errors import InputError


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def check_output_dir(
    out: str | Path, inputs: Iterable[str | Path | None] = (), *, marker: str | None = None, option: str = "--out"
) -> Path:
    """Refuse an output folder whose replacement could lose data; return it.

    Parameters
    ----------
    out
        The folder the job will create or replace.
    inputs
        The job's input files and folders (``None`` entries are skipped).
    marker
        A file every earlier output of this job holds (``report.json`` for ``RUN_DIR``): an existing non-empty
        folder without it is refused, since it is not ours to replace.
    option
        The option named in messages.

    Raises
    ------
    InputError
        If ``out`` is empty, ``.`` / ``..``, a symbolic link, an existing file, the working folder or one of
        its parents, equal to or containing an input, or an existing folder of something else.
    """
    text = str(out)
    p = Path(out)
    if not text.strip() or p.name in ("", ".", "..") or text.rstrip("/\\").endswith(("/.", "/..")):
        raise InputError(f"{option} {text!r}: not a plain folder path (name a new or earlier output folder)")
    if p.is_symlink():
        raise InputError(f"{option} {p}: is a symbolic link; name the folder itself")
    if p.exists() and not p.is_dir():
        raise InputError(f"{option} {p}: is an existing file, not a folder; refusing to replace it")
    target = p.resolve()
    if _inside(Path.cwd().resolve(), target):
        raise InputError(f"{option} {p}: is the working folder or one of its parents; refusing to replace it")
    if target == Path(target.anchor) or target == Path.home().resolve():
        raise InputError(f"{option} {p}: refusing to replace the root or home folder")
    for item in inputs:
        if item is None:
            continue
        src = Path(item).resolve()
        if _inside(src, target):
            raise InputError(f"{option} {p}: equals or contains the input {item}; choose another folder")
    if marker is not None and p.is_dir():
        try:
            entries = os.listdir(p)
        except OSError as exc:
            raise InputError(f"{option} {p}: cannot read ({exc.strerror or exc})") from None
        if entries and marker not in entries:
            raise InputError(f"{option} {p}: exists and is not an earlier output (no {marker}); refusing to replace it")
    return p


def check_output_file(path: str | Path, *, option: str = "--out") -> Path:
    """Refuse a file output that names a folder or lies in a folder that is a file; return it.

    Raises
    ------
    InputError
        If ``path`` is empty, an existing folder, or its parent exists and is not a folder.
    """
    text = str(path)
    p = Path(path)
    if not text.strip() or p.name in ("", ".", ".."):
        raise InputError(f"{option} {text!r}: not a file path")
    if p.is_dir():
        raise InputError(f"{option} {p}: is a folder, expected a file name")
    parent = p.parent
    if parent.exists() and not parent.is_dir():
        raise InputError(f"{option} {p}: {parent} is a file, not a folder")
    return p
