"""The truth document reader: bad files are refused with the file named."""

import pytest

from retailmap.documents.truth import read_truth
from retailmap.errors import TruthError


def test_bad_truth_files(tmp_path):
    """Missing files, non-JSON and other versions raise TruthError naming the file."""
    with pytest.raises(TruthError, match="not found"):
        read_truth(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(TruthError, match=r"bad\.json"):
        read_truth(tmp_path / "bad.json")
    (tmp_path / "v2.json").write_text('{"version": 2}')
    with pytest.raises(TruthError, match="version"):
        read_truth(tmp_path / "v2.json")


def test_processing_does_not_load_the_simulator():
    """Processing and evaluation read truth through retailmap.documents, never importing retailmap.sim."""
    import subprocess
    import sys

    code = (
        "import sys, retailmap.processing, retailmap.documents.truth; "
        "print(sorted(m for m in sys.modules if m.startswith('retailmap.sim')))"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    assert out.strip() == "[]"
