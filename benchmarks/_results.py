"""Shared by the benchmark scripts: where the repo and the shared data are, and how RESULTS.md is updated."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import re
import resource
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "RESULTS.md"
SHARED = Path(os.environ.get("RETAILMAP_SHARED_DATA", REPO.parent / "shared" / "data"))


def cpu_s() -> float:
    """CPU seconds of this process and its finished children (LKH, the exact solver's second MIP copy)."""
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own_cpu_s() + kids.ru_utime + kids.ru_stime


def own_cpu_s() -> float:
    """CPU seconds of this process alone: about the wall time of its solves on an idle machine."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    return own.ru_utime + own.ru_stime


def machine() -> str:
    """One line naming the machine and the date, for the top of a section."""
    return (
        f"Machine: {platform.machine()} {platform.system()}, {os.cpu_count()} CPUs, Python "
        f"{platform.python_version()}; run {_dt.datetime.now().strftime('%Y-%m-%d %H:%M')}."
    )


TOP = "# Benchmark results"
_RUN = re.compile(r"(20\d\d-\d\d-\d\d)(?: (\d\d:\d\d))?")


def write_section(title: str, body: str) -> None:
    """Replace section ``## title`` of RESULTS.md in place (or append it), keeping the other sections.

    The index at the top (:func:`with_index`) is rewritten with it.
    """
    head = f"## {title}"
    old = RESULTS.read_text(encoding="utf-8") if RESULTS.is_file() else TOP + "\n"
    text = f"{head}\n\n{body.strip()}\n"
    if head in old:
        start = old.index(head)
        nxt = old.find("\n## ", start + len(head))
        new = old[:start] + text + ("\n" + old[nxt + 1 :] if nxt >= 0 else "")
    else:
        new = old.rstrip("\n") + "\n\n" + text
    RESULTS.write_text(with_index(new), encoding="utf-8")


def section_titles(text: str) -> list[str]:
    """The ``## `` section titles of a RESULTS.md text, in order."""
    return [ln[3:].strip() for ln in text.splitlines() if ln.startswith("## ")]


def writers_of(title: str) -> list[str]:
    """The benchmark scripts that write section ``title`` (their source holds the title as a string literal)."""
    found = []
    for script in sorted(RESULTS.parent.glob("*.py")):
        if script.name == "_results.py":
            continue
        src = script.read_text(encoding="utf-8")
        if f'"{title}"' in src or f'"## {title}"' in src:
            found.append(script.name)
    return found


def with_index(text: str) -> str:
    """``text`` with its top (before the first section) replaced by the index: each section, its script, its run.

    Notes
    -----
    Generated, like every section: ``python benchmarks/_results.py`` rewrites it alone. A section no script
    writes shows ``(none)``, which the test suite refuses.
    """
    first = text.find("\n## ")
    sections = text[first + 1 :] if first >= 0 else ""
    rows = []
    for title in section_titles(sections):
        start = sections.index(f"## {title}\n")
        end = sections.find("\n## ", start + 3)
        run = _RUN.search(sections[start : end if end >= 0 else len(sections)])
        when = " ".join(g for g in run.groups() if g) if run else "?"
        scripts = ", ".join(f"`benchmarks/{w}`" for w in writers_of(title)) or "(none)"
        rows.append(f"| {title} | {scripts} | {when} |")
    index = "\n".join(
        [
            TOP,
            "",
            "Every section below is written by the script named here, findings included (computed from its table);",
            "this index is rewritten with each section (`python benchmarks/_results.py` rewrites it alone).",
            "",
            "| section | written by | run |",
            "|---|---|---|",
            *rows,
        ]
    )
    return index + "\n\n" + sections.rstrip("\n") + "\n"


def read_section(title: str) -> str:
    """The body of section ``## title`` of RESULTS.md as it stands (without its heading)."""
    text = RESULTS.read_text(encoding="utf-8")
    head = f"## {title}"
    start = text.index(head) + len(head)
    end = text.find("\n## ", start)
    return text[start : end if end >= 0 else len(text)].strip()


def table(body: str, header_start: str) -> list[list[str]]:
    """The cells of the rows of the first markdown table in ``body`` whose header starts with ``header_start``."""
    lines = body.splitlines()
    first = next(i for i, ln in enumerate(lines) if ln.startswith(header_start))
    rows = []
    for ln in lines[first + 2 :]:
        if not ln.startswith("| "):
            break
        rows.append([c.strip() for c in ln.strip().strip("|").split("|")])
    return rows


def without_findings(body: str) -> str:
    """``body`` without its paragraphs that start with "Findings" (to be recomputed)."""
    paras = body.split("\n\n")
    return "\n\n".join(p for p in paras if not p.lstrip().startswith("Findings")).strip()


def refreshed(stamp_note: str = "--findings-only") -> str:
    """The line saying findings were recomputed from a section's own table, with the date."""
    return f"(Findings recomputed from the table above on {_dt.datetime.now():%Y-%m-%d %H:%M} by `{stamp_note}`.)"


if __name__ == "__main__":
    RESULTS.write_text(with_index(RESULTS.read_text(encoding="utf-8")), encoding="utf-8")
    print(RESULTS.read_text(encoding="utf-8").split("\n## ")[0])
