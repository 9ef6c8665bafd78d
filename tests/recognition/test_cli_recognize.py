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
    assert det["label"] == "p2" and det["name"] == "Product 2" and det["unknown"] is False
    assert set(det) == {"x", "y", "w", "h", "label", "name", "confidence", "unknown", "score", "probs"}
    assert 0 < det["confidence"] <= 1 and doc["warnings"] == []
    assert abs(sum(det["probs"].values()) - 1) < 1e-3 and len(det["probs"]) <= 5
    assert cv2.imread(str(ann)).shape == (240, 320, 3)
    assert main(["recognize", "--catalog", str(root), *ppm, str(img1), str(img2)]) == 0
    cap = capsys.readouterr()
    many = json.loads(cap.out)
    assert isinstance(many, list) and [m["image"] for m in many] == [str(img1), str(img2)]
    assert many[1]["detections"] == [] and "no product found" in many[1]["warnings"][0]
    assert "no product found" in cap.err


def test_catalog_add_then_recognized(tmp_path, capsys):
    """`catalog add` puts a new product (its images, a products.csv row) in the catalog; it is then found."""
    root = tmp_path / "cat"
    write_catalog(root, seeds=(1, 2))
    face = tmp_path / "crop.png"
    cv2.imwrite(str(face), face_at_scale(3))
    assert (
        main(["catalog", "add", str(root), "--id", "p3", "--name", "New pack", "--size-m", "0.1", "0.15", str(face)])
        == 0
    )
    assert json.loads(capsys.readouterr().out)["products"] == 3
    assert (root / "templates" / "p3").is_dir() and "p3,New pack" in (root / "products.csv").read_text()
    img = tmp_path / "a.png"
    cv2.imwrite(str(img), paste(canvas(), face_at_scale(3), (150, 110)))
    assert main(["recognize", "--catalog", str(root), "--pixels-per-metre", str(PPM), str(img)]) == 0
    det = json.loads(capsys.readouterr().out)["detections"][0]
    assert det["label"] == "p3" and det["name"] == "New pack"
    for bad in (
        ["--id", "../x", str(face)],
        ["--id", "p4", str(tmp_path / "none.png")],
        ["--id", "p5", "--department", "zz", str(face)],
    ):
        assert main(["catalog", "add", str(root), *bad]) == 2
        assert "\n" not in capsys.readouterr().err.strip()


def test_missing_image_exit_2(tmp_path, capsys):
    """An unreadable image is a one-line error with exit code 2; so is a catalog without templates."""
    root = tmp_path / "cat"
    write_catalog(root, seeds=(1,))
    assert main(["recognize", "--catalog", str(root), str(tmp_path / "none.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "none.png" in err and "\n" not in err
    assert main(["catalog", "build", str(tmp_path / "empty")]) == 2
