"""Looking at facings in a run's frames: synthetic frames of one shelf face rendered through the real camera
model, with laser scans of the face and of a box in front of part of it."""

from __future__ import annotations

import math
from collections.abc import Iterator

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.camera import CameraModel, project_points
from retailmap.geometry import Pose2D
from retailmap.memory.confidence import Slot
from retailmap.memory.gap_evidence import judge_candidates
from retailmap.memory.run_docs import SideRecord
from retailmap.memory.shelf_view import Facing, ViewParams, _incidence_deg, edge_fraction, look_at_facings, mean_chroma
from retailmap.upload.records import Frame, PoseTrack, ScanSet, Upload

FACE_Y = 1.0  # the shelf face runs along y = 1 m, x from 3 to 0 (the robot drives -x with the shelf on its right)
SIDE = SideRecord(0, 0, (3.0, FACE_Y), (0.0, FACE_Y), 3.0)
STOCKED = (0.9, 1.1)  # along the side (from x = 3): a printed pack
EMPTY = (1.4, 1.6)  # the shelf back
HIDDEN = (2.0, 2.2)  # the back, behind a box at laser height
Z = (0.2, 0.4)
ROBOT_Y = FACE_Y - 0.61


def _pack(rng: np.random.Generator) -> np.ndarray:
    """A pack's print: coloured background, text and a logo."""
    img = np.full((200, 200, 3), (40, 160, 220), np.uint8)
    for k in range(4):
        cv2.putText(img, "ACME" if k % 2 else "Max 500", (8, 40 + 45 * k), cv2.FONT_HERSHEY_SIMPLEX, 1.1,
                    (255, 255, 255), 3)  # fmt: skip
    cv2.circle(img, (140, 150), 30, (30, 30, 160), -1)
    return np.clip(img + rng.normal(0, 3, img.shape), 0, 255).astype(np.uint8)


def _plain(rng: np.random.Generator) -> np.ndarray:
    """A pack without print: one flat green, sensor noise."""
    return np.clip(np.full((200, 200, 3), (60, 170, 70), np.float64) + rng.normal(0, 3, (200, 200, 3)), 0, 255).astype(
        np.uint8
    )


def _render(
    cam: CameraModel,
    pose: Pose2D,
    rng: np.random.Generator,
    packs: tuple[tuple[float, float], ...],
    plain: tuple[tuple[float, float], ...] = (),
) -> np.ndarray:
    """The shelf back (dark grey, sensor noise) with a printed pack pasted on each place of ``packs`` and a
    plain one on each of ``plain``."""
    img = np.clip(rng.normal(55, 3, (cam.height, cam.width, 3)), 0, 255).astype(np.uint8)
    for (a, b), art in [*((q, _pack) for q in packs), *((q, _plain) for q in plain)]:
        pa, pb = SIDE.point(a), SIDE.point(b)
        quad = np.array([[*pa, Z[1]], [*pb, Z[1]], [*pb, Z[0]], [*pa, Z[0]]])  # top-left, top-right, ...
        px, _ = project_points(cam, pose, quad)
        if np.all(np.isfinite(px)):
            src = np.float32([[0, 0], [199, 0], [199, 199], [0, 199]])
            h = cv2.getPerspectiveTransform(src, px.astype(np.float32))
            pack = cv2.warpPerspective(art(rng), h, (cam.width, cam.height))
            mask = cv2.warpPerspective(np.full((200, 200), 255, np.uint8), h, (cam.width, cam.height)) > 0
            img[mask] = pack[mask]
    return img


def _upload(
    n: int = 40, packs: tuple[tuple[float, float], ...] = (STOCKED,), plain: tuple[tuple[float, float], ...] = ()
) -> Upload:
    """A drive along the face, one frame every 0.075 m, and half-degree laser scans (a box in front of HIDDEN);
    a printed pack stands on each place of ``packs``, a plain one on each of ``plain``."""
    cam = CameraModel()
    stamps = np.arange(n, dtype=np.float64) * 0.25
    xs = 3.2 - 0.075 * np.arange(n)
    poses = np.column_stack([xs, np.full(n, ROBOT_Y), np.full(n, math.pi)])
    track = PoseTrack(stamps, poses)
    angles = np.radians(np.arange(-180.0, 180.0, 0.5))
    ranges = np.full((n, angles.size), np.inf, np.float32)
    for i, (x, y, yaw) in enumerate(poses):
        for j, ang in enumerate(angles):
            u = np.array([math.cos(yaw + ang), math.sin(yaw + ang)])
            if u[1] <= 1e-6:
                continue
            t = (FACE_Y - y) / u[1]
            hx = x + t * u[0]
            tb = (FACE_Y - 0.2 - y) / u[1]  # the box: 0.6 m wide, 0.2 m before the face, centred on HIDDEN
            bx = x + tb * u[0]
            if abs(bx - (3.0 - sum(HIDDEN) / 2)) <= 0.3:
                ranges[i, j] = tb
            elif 0.0 <= hx <= 3.0:
                ranges[i, j] = t
    scans = ScanSet(stamps, angles, ranges, 0.05, 20.0)
    rng = np.random.default_rng(7)
    images = [_render(cam, Pose2D(*p), rng, packs, plain) for p in poses]

    def frames() -> Iterator[Frame]:
        return (Frame(i, float(stamps[i]), images[i]) for i in range(n))

    return Upload(cam, track, scans, frames, n, stamps, None, {})  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def drive() -> Upload:
    return _upload()


def test_facings_judged_stocked_empty_and_hidden(drive: Upload) -> None:
    """The printed pack is ``stocked``, the bare back ``empty``, the back behind the box ``not_seen`` (in view
    but never clear), each from several frames."""
    fac = [Facing(k, SIDE, a + 0.01, b - 0.01, *Z) for k, (a, b) in enumerate((STOCKED, EMPTY, HIDDEN))]
    got = look_at_facings(drive, drive.poses, fac)
    assert got[0].verdict == "stocked" and got[0].clear >= 2 and got[0].edge_fraction is not None
    assert got[0].edge_fraction > 3 * ViewParams().max_edge_fraction
    assert got[1].verdict == "empty" and got[1].clear >= 2 and got[1].edge_fraction is not None
    assert got[1].edge_fraction < 0.2 * ViewParams().max_edge_fraction
    assert got[2].verdict == "not_seen" and got[2].in_view >= 2 and got[2].clear == 0


def test_candidates_split_into_gaps_and_not_seen(drive: Upload) -> None:
    """Only the empty facing becomes a gap; the others are listed with why; without frames none is a gap."""
    slots = [Slot(k, 0, 0, a, b, SIDE.point((a + b) / 2), f"p{k}", 2, 0.9, 1)
             for k, (a, b) in enumerate((STOCKED, EMPTY, HIDDEN))]  # fmt: skip
    cands = [(s, "confirmed") for s in slots]
    levels = [Z, (0.48, 0.73)]
    gaps, unseen = judge_candidates(cands, [SIDE], {0: 0.0}, 0.01, levels, {}, (drive, drive.poses), ViewParams())
    assert [g.slot.product_id for g in gaps] == ["p1"] and gaps[0].view is not None
    assert [(n.slot.product_id, n.reason) for n in unseen] == [("p0", "stocked"), ("p2", "hidden")]
    gaps, unseen = judge_candidates(cands, [SIDE], {0: 0.0}, 0.01, levels, {}, None, ViewParams())
    assert gaps == [] and {n.reason for n in unseen} == {"no_frames"}


def test_offset_rectangle_misses_the_pack(drive: Upload) -> None:
    """A facing looked at 0.3 m beside the pack (the bare back) is empty: the verdict follows the place."""
    a, b = STOCKED
    got = look_at_facings(drive, drive.poses, [Facing(0, SIDE, a + 0.3, b + 0.3, *Z)])
    assert got[0].verdict == "empty"


@settings(max_examples=25, deadline=None)
@given(level=st.floats(20, 230), noise=st.floats(0, 4), seed=st.integers(0, 2**16))
def test_plain_panel_has_no_edges_print_has(level: float, noise: float, seed: int) -> None:
    """Any plain panel under sensor noise of up to 4 grey levels reads as bare; any pack print does not."""
    rng = np.random.default_rng(seed)
    p = ViewParams()
    gray = np.clip(rng.normal(level, noise, (80, 80)), 0, 255).astype(np.uint8)
    mask = np.zeros((80, 80), bool)
    mask[10:70, 10:70] = True
    assert edge_fraction(gray, mask, p) <= p.max_edge_fraction / 5
    pack = cv2.cvtColor(cv2.resize(_pack(rng), (80, 80)), cv2.COLOR_BGR2GRAY)
    assert edge_fraction(pack, mask, p) > 2 * p.max_edge_fraction


def test_views_far_off_the_face_normal_are_not_used(drive: Upload) -> None:
    """Only frames seeing the facing within ``max_incidence_deg`` of the face's normal count (seed 42: a camera
    around a unit's corner saw a stocked end facing edge-on and read it bare); frontal views still judge it."""
    a, b = EMPTY
    fac = [Facing(0, SIDE, a + 0.01, b - 0.01, *Z)]
    counts = {}
    for deg in (90.0, 50.0, 20.0, 10.0):
        got = look_at_facings(drive, drive.poses, fac, ViewParams(max_incidence_deg=deg))[0]
        counts[deg] = got.in_view
        assert got.verdict == "empty"
    # this drive films the face within 30 degrees of its normal (the camera's field of view): the default
    # keeps every view; narrower limits drop the obliquer ones
    assert counts[90.0] == counts[50.0] > counts[20.0] > counts[10.0] >= 2
    # the angle against the side's line, either way along it
    assert _incidence_deg(np.array([0.0, 0.61]), np.array([-3.0, 0.0])) == pytest.approx(0.0)
    assert _incidence_deg(np.array([0.61, 0.61]), np.array([-3.0, 0.0])) == pytest.approx(45.0)
    assert _incidence_deg(np.array([-0.61, 0.61]), np.array([-3.0, 0.0])) == pytest.approx(45.0)


def test_a_plain_coloured_pack_is_not_the_shelf_back() -> None:
    """Seed 54: a pack without print shows the back's few edges but not its lack of colour: ``stocked``; the
    bare back beside it is still ``empty``."""
    drive = _upload(packs=(), plain=(EMPTY,))
    fac = [Facing(k, SIDE, a + 0.01, b - 0.01, *Z) for k, (a, b) in enumerate((EMPTY, STOCKED))]
    got = look_at_facings(drive, drive.poses, fac)
    assert got[0].edge_fraction is not None and got[0].edge_fraction <= ViewParams().max_edge_fraction / 5
    assert got[0].verdict == "stocked" and got[1].verdict == "empty"
    assert look_at_facings(drive, drive.poses, fac, ViewParams(max_chroma=255))[0].verdict == "empty"


@settings(max_examples=25, deadline=None)
@given(level=st.floats(20, 230), noise=st.floats(0, 4), hue=st.integers(0, 179), seed=st.integers(0, 2**16))
def test_grey_panels_are_neutral_coloured_ones_not(level: float, noise: float, hue: int, seed: int) -> None:
    """Any grey panel under sensor noise of up to 4 levels has under half ``max_chroma``; any panel of any hue
    at the saturation of packaging art (the simulator's plainest pack: mean chroma 44) has more than it."""
    rng = np.random.default_rng(seed)
    p = ViewParams()
    mask = np.zeros((60, 60), bool)
    mask[5:55, 5:55] = True
    grey = np.clip(rng.normal(level, noise, (60, 60, 3)), 0, 255).astype(np.uint8)
    assert mean_chroma(grey, mask) <= p.max_chroma / 2
    hsv = np.full((60, 60, 3), (hue, 90, 200), np.uint8)  # value 200, saturation 90 / 255: chroma about 70
    colour = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)
    assert mean_chroma(colour, mask) > p.max_chroma
