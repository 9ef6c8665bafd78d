"""Replacing an output folder safely: assembled aside, swapped in whole, stale leftovers of a killed run cleaned.

:class:`StagedDir` is how ``RUN_DIR`` is written. The staging folder ``.<name>.staging-<pid>-<random>`` lies
beside the target (same file system, so the swap is two renames); its name carries the writer's pid, so the
next run can tell a folder left by a SIGKILL (its writer is gone: removed) from one a concurrent run is still
filling (kept). A swap interrupted between its two renames leaves ``.<name>.old`` without ``<name>``: the next
run puts it back before anything else, so the earlier result is never lost.
"""

from __future__ import annotations

import logging
import os
import re
import shutil
import tempfile
from pathlib import Path
from types import TracebackType

from ..errors import InputError

log = logging.getLogger(__name__)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def clean_stale(target: Path) -> list[Path]:
    """Remove staging folders of ``target`` whose writer process is gone; restore an interrupted swap.

    Returns
    -------
    list of Path
        The folders removed.
    """
    parent, name = target.parent, target.name
    old = parent / f".{name}.old"
    if old.is_dir() and not target.exists():
        old.rename(target)  # killed between the two renames of a swap: the earlier result comes back
        log.warning("%s: restored from %s (a run was killed while replacing it)", target, old.name)
    pattern = re.compile(rf"^\.{re.escape(name)}\.staging-(\d+)-")
    removed: list[Path] = []
    if not parent.is_dir():
        return removed
    for entry in parent.iterdir():
        m = pattern.match(entry.name)
        if (m and not _pid_alive(int(m.group(1)))) or (entry == old and target.exists()):
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    if removed:
        log.warning("removed %d stale staging folder(s) of %s left by a killed run", len(removed), target)
    return removed


class StagedDir:
    """A staging folder that becomes ``target`` only when the ``with`` block succeeds.

    On success the old ``target`` (if any) is replaced and the new folder gets the user's normal permissions
    (``0777 & ~umask``, not the ``0700`` of a temporary folder); on an exception the staging folder is removed
    and ``target`` is left exactly as it was. Stale staging folders of the same target are removed on entry
    (:func:`clean_stale`).

    Raises
    ------
    InputError
        On entry, if ``target`` exists and is not a folder.
    """

    def __init__(self, target: str | Path) -> None:
        self.target = Path(target)
        self.path = Path()

    def __enter__(self) -> Path:
        if self.target.exists() and not self.target.is_dir():
            raise InputError(f"{self.target}: exists and is not a folder; refusing to replace it")
        self.target.parent.mkdir(parents=True, exist_ok=True)
        clean_stale(self.target)
        prefix = f".{self.target.name}.staging-{os.getpid()}-"
        self.path = Path(tempfile.mkdtemp(prefix=prefix, dir=self.target.parent))
        return self.path

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if exc_type is not None:
            shutil.rmtree(self.path, ignore_errors=True)
            return
        self.path.chmod(0o777 & ~_umask())
        if self.target.exists():
            old = self.target.with_name(f".{self.target.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            self.target.rename(old)
            self.path.rename(self.target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            self.path.rename(self.target)
