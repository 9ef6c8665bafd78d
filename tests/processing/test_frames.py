"""Recognition over a stream of frames: every pool gives the one-worker answer, in frame order."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from retailmap.processing.frames import recognize_frames
from retailmap.recognition.library import build_library
from retailmap.recognition.nn import hnsw
from tests.recognition.synth import PARAMS, PPM, canvas, face_at_scale, paste, write_catalog


@pytest.fixture(scope="module")
def synth_library(tmp_path_factory):
    return build_library(write_catalog(tmp_path_factory.mktemp("catalog")), PARAMS, pixels_per_metre=PPM)


def _frames(n: int) -> list[tuple[int, np.ndarray]]:
    out = []
    for i in range(n):
        img = canvas(seed=i)
        img = paste(img, face_at_scale(1 + i % 3), (90.0 + 7 * i, 120.0))
        img = paste(img, face_at_scale(1 + (i + 1) % 3), (230.0, 110.0 + 3 * i))
        out.append((10 * i, img))
    return out


def _run(frames, library, workers: int, pool: str):
    return list(
        recognize_frames(
            iter(frames),
            catalog_root=library.cache_file.parent,  # unused by the pools
            library=library,
            params=PARAMS,
            pixels_per_metre=PPM,
            workers=workers,
            pool=pool,
        )
    )


@pytest.mark.parametrize("pool", ["threads", "processes"])
def test_pools_match_one_worker_in_order(synth_library, pool):
    frames = _frames(7)
    one = _run(frames, synth_library, 1, pool)
    many = _run(frames, synth_library, 2, pool)
    assert [r.index for r in many] == [i for i, _ in frames]
    assert [r.detections for r in many] == [r.detections for r in one]
    assert sum(len(r.detections) for r in one) >= 10  # the frames hold products, so the check has teeth
    assert {d.label for r in one for d in r.detections} >= {"p1", "p2", "p3"}


def test_threads_restore_settings_and_use_one_library(synth_library):
    frames = _frames(4)
    seen: set[int] = set()
    before = hnsw._QUERY_THREADS[0]
    import retailmap.processing.frames as fr

    real = fr._recognized

    def spy(index, image, library, params):
        seen.add(id(library))
        assert threading.current_thread() is not threading.main_thread()
        return real(index, image, library, params)

    fr._recognized = spy
    try:
        _run(frames, synth_library, 2, "threads")
    finally:
        fr._recognized = real
    assert seen == {id(synth_library)}
    assert hnsw._QUERY_THREADS[0] == before
