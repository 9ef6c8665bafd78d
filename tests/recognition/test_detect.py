"""recognize's own checks (an empty image pyramid is a ConfigError) and whole-image ranking without detections."""

import dataclasses

import cv2
import numpy as np
import pytest

from retailmap.errors import ConfigError
from retailmap.recognition import Detection, build_library, rank_classes, recognize, recognize_frame
from retailmap.recognition.detect import _small_shelf
from retailmap.recognition.params import RecognitionParams

from .synth import PARAMS, PPM, canvas, face_at_scale, paste


def test_empty_pyramid_is_refused(synth_library):
    """RecognitionParams refuses an empty pyramid; one forced past validation still raises ConfigError."""
    with pytest.raises(ConfigError, match="pyramid"):
        dataclasses.replace(PARAMS, pyramid=())
    forced = dataclasses.replace(PARAMS)
    object.__setattr__(forced, "pyramid", ())
    with pytest.raises(ConfigError, match="at least one image scale"):
        recognize(canvas(), synth_library, forced)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_no_detection_ranks_by_whole_image_votes(synth_library, seed):
    """With every detection held back (threshold out of reach) the votes summed over the image name the product.

    ``Recognition.votes`` sums every match; the whole-image verification needs sparse features (none here), so
    the ranking keeps to the heat maxima, led by the same product; a detection, when there is one, comes first.
    """
    img = paste(canvas(), face_at_scale(seed), (160, 120))
    strict = dataclasses.replace(PARAMS, threshold=1e9, vote_floor=0.0)  # every class keeps its heat map
    res = recognize_frame(img, synth_library, strict)
    assert res.detections == []
    assert res.votes is not None and res.votes.shape == (synth_library.n_classes,)
    want = synth_library.product_ids.index(f"p{seed}")
    assert int(np.argmax(res.votes)) == want
    ranked = rank_classes(res, synth_library)
    assert ranked[0] == f"p{seed}"
    assert sorted(ranked) == sorted(synth_library.product_ids)
    assert rank_classes(res, synth_library, img, strict) == ranked  # no sparse features: nothing to verify
    normal = recognize_frame(img, synth_library, PARAMS)
    assert normal.detections and rank_classes(normal, synth_library)[0] == normal.detections[0].probs[0][0]


def test_detections_below_the_threshold_do_not_name_the_photo(synth_library):
    """A detection under ``threshold`` (a small view admitted by ``threshold_small_px``) is not the photo's label.

    The whole-image ranking treats it as if nothing had been detected: the ranking equals the one without it.
    """
    img = paste(canvas(), face_at_scale(2), (160, 120))
    res = recognize_frame(img, synth_library, dataclasses.replace(PARAMS, vote_floor=0.0))
    assert res.detections
    ghost = dataclasses.replace(res.detections[0], score=0.5 * PARAMS.threshold, probs=(("p3", 1.0),))
    weak = res._replace(detections=[ghost])
    assert rank_classes(weak, synth_library) == rank_classes(res._replace(detections=[]), synth_library)
    assert rank_classes(weak, synth_library)[0] == "p2"


def test_whole_image_verification_names_the_winner_and_the_heat_ranks_the_rest(synth_catalog):
    """Without a detection the verified vote-sum winner leads; the runners-up follow the heat maxima, not the
    vote sums (classes that gather votes on any photo would push a product's near variants out of the top 5)."""
    lib = build_library(synth_catalog, dataclasses.replace(PARAMS, verify_top=3), pixels_per_metre=PPM, cache=False)
    face = cv2.resize(face_at_scale(3), None, fx=2.0, fy=2.0, interpolation=cv2.INTER_LINEAR)
    img = paste(canvas((360, 320)), face, (160, 180))
    p = dataclasses.replace(lib.params, threshold=1e9, vote_floor=0.0)
    res = recognize_frame(img, lib, p)
    assert res.detections == [] and res.votes is not None
    heat = rank_classes(res, lib)  # no image: no whole-image verification, the heat maxima alone
    others = [c for c in heat if c != "p3"]
    votes = np.zeros(lib.n_classes)  # the vote sums rank the other classes against the heat, p3 last
    for rank, pid in enumerate([*reversed(others), "p3"]):
        votes[lib.product_ids.index(pid)] = 10.0 - rank
    ranked = rank_classes(res._replace(votes=votes), lib, img, p)
    assert ranked == ["p3", *others]


def _det(h: float, score: float) -> Detection:
    return Detection(0.0, 0.0, h / 3, h, "p1", score, (("p1", 1.0),))


def test_a_shelf_of_small_products_is_three_full_threshold_detections_under_the_small_height():
    """The first-pass estimate behind an enlarged level: enough detections at the full threshold, median height
    under ``small_shelf_px``; detections admitted only by the small-view share do not count."""
    p = RecognitionParams(threshold=0.2, small_shelf_px=100.0, small_shelf_detections=3)
    assert _small_shelf([_det(60, 0.3), _det(70, 0.3), _det(100, 0.3)], p)
    assert not _small_shelf([_det(70, 0.3), _det(100, 0.3), _det(100, 0.3)], p)  # median 100: 120 px products
    assert not _small_shelf([_det(60, 0.3), _det(70, 0.3)], p)  # two products: not a shelf
    assert not _small_shelf([_det(60, 0.3), _det(70, 0.3), _det(60, 0.1)], p)  # one below the threshold
    assert not _small_shelf([_det(60, 0.3), _det(200, 0.3), _det(300, 0.3)], p)  # a medium / close shot
    assert not _small_shelf([], p)


def test_an_enlarged_level_is_skipped_for_a_large_product(synth_library, monkeypatch):
    """With the first pass on, a level above the first runs only for a shelf of small products: a single large
    product is described once (the first level alone), and the level runs when the estimate says so."""
    import retailmap.recognition.detect as detect

    calls: list[tuple[int, ...]] = []
    real = detect.describe

    def counted(img, *args, **kwargs):
        calls.append(img.shape)
        return real(img, *args, **kwargs)

    monkeypatch.setattr(detect, "describe", counted)
    img = paste(canvas(), face_at_scale(2), (160, 120))
    two = dataclasses.replace(PARAMS, pyramid_first_pass=True, pyramid=(1.0, 1.5))
    found = recognize_frame(img, synth_library, two).detections
    assert found and found[0].h > PARAMS.small_shelf_px and calls == [img.shape]
    monkeypatch.setattr(detect, "_small_shelf", lambda first, params: True)
    recognize_frame(img, synth_library, two)
    assert calls[1:] == [img.shape, (360, 480, 3)]  # the first level, then the image enlarged 1.5x
    assert RecognitionParams().pyramid == (1.0,)  # robot frames: one level
