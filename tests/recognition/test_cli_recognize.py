import json

import cv2

from retailmap.cli import main

from .synth import PPM, canvas, face_at_scale, paste, write_catalog


def test_catalog_build_and_recognize(tmp_path, capsys):
    """`catalog build` prints a summary; `recognize` writes JSON with the pasted product and an annotated image."""
    root = tmp_path / "cat"
    write_catalog(root)
    ppm = ["--pixels-per-metre", str(PPM)]
    assert main(["catalog", "build", str(root), *ppm]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["products"] == 3 and summary["descriptors"] > 0
    img1, img2 = tmp_path / "a.png", tmp_path / "b.png"
    cv2.imwrite(str(img1), paste(canvas(), face_at_scale(2), (150, 110)))
    cv2.imwrite(str(img2), canvas(seed=4))
    out = tmp_path / "out.json"
    ann = tmp_path / "ann.png"
    assert main(["recognize", "--catalog", str(root), *ppm, str(img1), "--json", str(out), "--image", str(ann)]) == 0
    doc = json.loads(out.read_text())
    assert doc["image"] == str(img1)
    det = doc["detections"][0]
    assert det["label"] == "p2" and set(det) == {"x", "y", "w", "h", "label", "score", "probs"}
    assert abs(sum(det["probs"].values()) - 1) < 1e-3 and len(det["probs"]) <= 5
    assert cv2.imread(str(ann)).shape == (240, 320, 3)
    assert main(["recognize", "--catalog", str(root), *ppm, str(img1), str(img2)]) == 0
    many = json.loads(capsys.readouterr().out)
    assert isinstance(many, list) and [m["image"] for m in many] == [str(img1), str(img2)]
    assert many[1]["detections"] == []


def test_missing_image_exit_2(tmp_path, capsys):
    """An unreadable image is a one-line error with exit code 2; so is a catalog without templates."""
    root = tmp_path / "cat"
    write_catalog(root, seeds=(1,))
    assert main(["recognize", "--catalog", str(root), str(tmp_path / "none.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "none.png" in err and "\n" not in err
    assert main(["catalog", "build", str(tmp_path / "empty")]) == 2
