"""The benchmark scripts are not a package: tests import them with ``benchmarks/`` put on ``sys.path`` meanwhile."""

import importlib
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="module")
def import_benchmark() -> Iterator[Callable[[str], ModuleType]]:
    """``import_benchmark("bench_x")`` imports ``benchmarks/bench_x.py`` (and what it imports from there)."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        yield importlib.import_module
    finally:
        sys.path.remove(str(BENCHMARKS))
