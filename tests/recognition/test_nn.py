import numpy as np
import pytest

from retailmap.recognition.nn import ExactIndex, HnswIndex, build_index
from retailmap.recognition.params import RecognitionParams


def _data(n=3000, q=300, d=32, seed=0):
    rng = np.random.default_rng(seed)
    return rng.random((n, d), dtype=np.float32), rng.random((q, d), dtype=np.float32)


def test_exact_matches_brute_force():
    """The exact backend returns the true k nearest neighbours and squared distances."""
    x, q = _data()
    dist, idx = ExactIndex.build(x).query(q, 3)
    full = ((q[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    ref = np.argsort(full, axis=1)[:, :3]
    assert (idx == ref).mean() > 0.999
    np.testing.assert_allclose(dist, np.take_along_axis(full, ref, 1), rtol=1e-4, atol=1e-4)


def test_hnsw_recall_against_exact():
    """HNSW recall@1 against exact is at least 0.95 on random 32-d data; distances are squared L2."""
    x, q = _data()
    _, ex = ExactIndex.build(x).query(q, 1)
    d, hn = HnswIndex.build(x, ef=64).query(q, 1)
    assert (ex[:, 0] == hn[:, 0]).mean() >= 0.95
    np.testing.assert_allclose(d[:, 0], ((q - x[hn[:, 0]]) ** 2).sum(axis=1), rtol=1e-4, atol=1e-5)


def test_k_is_clipped_and_backend_selection():
    """Asking for more neighbours than points returns all points; build_index honours params.backend."""
    x, q = _data(n=5, q=4)
    for backend in ("exact", "hnsw"):
        index = build_index(x, RecognitionParams(backend=backend))
        dist, idx = index.query(q, 10)
        assert dist.shape == (4, 5) and sorted(idx[0].tolist()) == [0, 1, 2, 3, 4]
        assert np.all(np.diff(dist, axis=1) >= -1e-6)


def test_hnsw_save_is_atomic(tmp_path):
    """A graph is saved through a temporary file: a save that fails midway leaves no file at the target and no
    temporary behind, and a finished save loads back with the same answers."""
    x = np.random.default_rng(3).random((300, 8), dtype=np.float32)
    index = HnswIndex.build(x, threads=1)
    path = tmp_path / "g.bin"
    index.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["g.bin"]
    again = HnswIndex.load(path, 8, 300, index.ef)
    np.testing.assert_array_equal(again.query(x[:20], 3)[1], index.query(x[:20], 3)[1])

    class Broken:
        def save_index(self, name):
            with open(name, "wb") as fh:
                fh.write(b"half a graph")
            raise RuntimeError("disk full")

    other = tmp_path / "h.bin"
    with pytest.raises(RuntimeError, match="disk full"):
        HnswIndex(Broken(), 300, 48).save(other)
    assert not other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.bin"]


def test_hnsw_build_is_deterministic():
    """Two default builds over the same descriptors give the same neighbours for every query ("same seed, same
    output"); a multi-threaded build would not promise this."""
    x, q = _data(n=4000, q=500, d=16, seed=5)
    a = build_index(x, RecognitionParams(backend="hnsw", hnsw_ef=8)).query(q, 2)
    b = build_index(x, RecognitionParams(backend="hnsw", hnsw_ef=8)).query(q, 2)
    np.testing.assert_array_equal(a[1], b[1])
    np.testing.assert_array_equal(a[0], b[0])
