"""The walkthrough notebook runs from top to bottom (so it cannot rot)."""

import nbformat
from nbclient import NotebookClient

from tests.conftest import REPO


def test_walkthrough_runs_and_shows_images(tmp_path):
    """Every cell executes without error and the notebook shows its images inline."""
    nb = nbformat.read(REPO / "notebooks" / "walkthrough.ipynb", as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "commit the notebook output-free"
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    images = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert images >= 6
