"""The recognition settings for photos of unknown scale and pose (:data:`PHOTO_PRESET`), and how they were chosen.

:class:`~.params.RecognitionParams` defaults serve robot frames, whose scale is known from laser depth. Photos
(``recognize`` and ``catalog build`` without ``--pixels-per-metre``) start from these overrides instead; a
``[recognition]`` table applies on top of them.

Measurements behind the photo-only fields (tuning half of the shelf scenes, ``scenes.split_products``):

- ``unknown_colour_coarse`` 0.25: on the tuning shelf scenes (55 wide shots) the largest coarse colour residual
  of a rightly labelled product was 0.23 (0.10-0.16 for 60-80 px products with a homography, which the 0.1
  bound called unknown: 3.5 % of the catalog's products); brand variants outside the catalog in other colours
  reach 0.24-0.36.
- ``threshold_small_px`` 110: 60-70 px high cartons in a wide shot are 20-25 px wide, narrower than a 24 px
  descriptor window; on 8 tuning wide shots the missed products were 58-70 px high with heat 0.03-0.22 at
  threshold 0.2. On 12 tuning wide shots (offline, one capture at threshold 0.1) 110 px gave recall 0.803 ->
  0.853, precision 0.944 -> 0.940, products outside the catalog labelled 7 -> 10 of 145; 90 px 0.837 / 0.944 /
  8; 140 px 0.862 / 0.923 / 16.
"""

from __future__ import annotations

PHOTO_PRESET = {
    "frame_step_px": 6,
    "scales": (0.28, 0.35, 0.5, 0.7, 1.0, 1.4),
    "rotations_deg": (-15.0, 0.0, 15.0),
    "descriptors_per_class": 4800,
    "threshold": 0.2,
    "verify_top": 3,
    "verify_extra": 1,
    "verify_power": 2.0,
    "scale_invariant": True,
    "pyramid": (1.0, 0.5, 1.5),
    "pyramid_first_pass": True,
    "hnsw_ef": 24,
    "open_set": True,
    "threshold_small_px": 110.0,
    "frame_min_contrast": 6.0,
}
"""Overrides for photos of unknown scale and pose (``pixels_per_metre=None``), the defaults of ``recognize`` and
``catalog build`` without ``--pixels-per-metre``. Products 50-600 px high in one photo: six template heights (56,
70, 100, 140, 200, 280 px for ``template_height_px`` 200) on the image, the image halved (products up to ~560
px), +-15 degree rotations, K_w raised to cover the 18 views (~270 descriptors a view); scale-invariant heat (vote
weight per product descriptor, stamps widening with the view) so that one threshold (0.2) serves every size; sparse
verification of the top 3 classes of each detection plus the class with most sparse matches in its box, inliers
weighted (1 + n)^2 on templates normalized to one working height; open set (a brand variant whose colours no catalog
template has is ``unknown``). The 6 px frame mesh (5 before) cuts the frame descriptors to 0.7x. For time (tuning
scenes, 24 products, CPU seconds): the halved image is searched only when the first pass found products in its range
(wide shots of small products skip it) and the HNSW beam is 24 (then 48 for robot frames): median 2.18 -> 1.57 CPU s per
photo, precision unchanged (0.977), recall 0.869 -> 0.859. The 56 px view (K_w 4000 -> 4800): wide shots missed
products of 59-65 px, below the 70 px view; on 15 tuning wide shots recall 0.657 -> 0.776 (0.812 with
``small_product_px``), precision 0.954 -> 0.951, products outside the catalog labelled 3 -> 7 of 167 (each the
vanilla variant of a catalog yoghurt, same colours). ``threshold_small_px`` 110: views under 110 px need
threshold x h / 110 (12 tuning wide shots, offline from one capture: recall 0.803 -> 0.853, precision 0.944 ->
0.940, outside the catalog labelled 7 -> 10 of 145; medium and close shots unchanged). The image enlarged 1.5x
(pyramid level 1.5), searched only for a shelf of small products (the first pass found at least 3 products at the
full threshold, median height under 100 px: 18 of 28 tuning wide shots, the others' median is the 100 px view, no
medium shot; under 110 px took 5 of 24 medium shots, 0.959 -> 0.950 precision there, no recall gained) and at the
full threshold for every view: 60-70 px cartons are 20-25 px wide, narrower than a 24 px descriptor window at the
photo's scale, and hold the descriptors of the 70-100 px views when enlarged. On 28 further tuning wide shots (seeds
12-39; the 12 above gave 0.853 where the held-out scenes gave 0.799) recall 0.815 -> 0.874, precision 0.927 ->
0.929, products outside the catalog labelled 13 -> 16 of 302 (each the vanilla variant of a catalog yoghurt), median
0.93 -> 1.74 CPU s per wide shot (every one enlarged; 0.877 / 0.928 / 17 of 302); with the ramp at the enlarged
level too, recall 0.904 but 41 of 302 outside the catalog labelled; level 1.3 instead of 1.5: 0.872 / 0.930 / 15 of
302, 1.70 CPU s.
Chosen on the tuning half of the shelf scenes (``scenes.split_products``,
seeds 0-99) and, for the earlier fields, on the grocery ``templates_extra_train`` photos and a tuning quarter
of the test photos (benchmarks/RESULTS.md). Robot frames (known scale) keep verification off: their labels are
already ~99.9 % right (rendered frames) and it would cost a sparse SIFT pass per detection."""
