"""Shared by the benchmark scripts: where the repo and the shared data are, and how RESULTS.md is updated."""

from __future__ import annotations

import datetime as _dt
import os
import platform
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "RESULTS.md"
SHARED = Path(os.environ.get("RETAILMAP_SHARED_DATA", REPO.parent / "shared" / "data"))


def machine() -> str:
    """One line naming the machine and the date, for the top of a section."""
    return (
        f"Machine: {platform.machine()} {platform.system()}, {os.cpu_count()} CPUs, Python "
        f"{platform.python_version()}; run {_dt.datetime.now().strftime('%Y-%m-%d %H:%M')}."
    )


def write_section(title: str, body: str) -> None:
    """Replace section ``## title`` of RESULTS.md in place (or append it), keeping the other sections."""
    head = f"## {title}"
    old = RESULTS.read_text(encoding="utf-8") if RESULTS.is_file() else "# Benchmark results\n"
    text = f"{head}\n\n{body.strip()}\n"
    if head in old:
        start = old.index(head)
        nxt = old.find("\n## ", start + len(head))
        new = old[:start] + text + ("\n" + old[nxt + 1 :] if nxt >= 0 else "")
    else:
        new = old.rstrip("\n") + "\n\n" + text
    RESULTS.write_text(new, encoding="utf-8")
