import numpy as np

from retailmap.sim.layout import face_sections, unit_faces
from retailmap.sim.records import Face, Obstacle, ShelfUnit


def _unit():
    return ShelfUnit(0, np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]), False)


def test_faces_run_clockwise():
    """A 2 x 1 m unit: faces bottom (right->left), left (up), top (left->right), right (down)."""
    faces = unit_faces(_unit())
    assert [e for e, _, _ in faces] == [0, 3, 2, 1]
    np.testing.assert_array_equal(faces[0][1], [2.0, 0.0])
    np.testing.assert_array_equal(faces[0][2], [0.0, 0.0])
    np.testing.assert_array_equal(faces[1][1], [0.0, 0.0])
    np.testing.assert_array_equal(faces[1][2], [0.0, 1.0])


def test_wall_edge_is_skipped():
    """A unit against the top wall (edge 2) films only three faces."""
    u = ShelfUnit(0, _unit().polygon, True, 2)
    assert [e for e, _, _ in unit_faces(u)] == [0, 3, 1]
    assert u.to_shelf().free_edges == (True, True, False, True)


def test_sections_centred():
    """2.0 m at 0.9 m sections: two sections with 0.1 m slack at each end; 0.45 m: none."""
    np.testing.assert_allclose(face_sections(2.0, 0.9), [[0.1, 1.0], [1.0, 1.9]])
    assert face_sections(0.45, 0.9).shape == (0, 2)


def test_texture_quad_image_order():
    """On the bottom face (driven -x, seen from y < 0), image left is the larger along-face position (smaller x)."""
    f = Face(0, 0, 0, np.array([2.0, 0.0]), np.array([0.0, 0.0]), np.zeros((0, 2)), ())
    np.testing.assert_allclose(f.normal, [0.0, 1.0])
    q = f.texture_quad(0.5, 0.8, 0.2, 0.4)
    # viewer at y < 0 looking +y has +x on the right: top-left (x=1.2), top-right (x=1.5)
    np.testing.assert_allclose(q, [[1.2, 0, 0.4], [1.5, 0, 0.4], [1.5, 0, 0.2], [1.2, 0, 0.2]])
    np.testing.assert_allclose(f.point(np.array([0.0, 2.0])), [[2.0, 0.0], [0.0, 0.0]])


def test_obstacle_footprint():
    """A 1 x 1 box at (1, 2) turned 90 deg has the same corners set as unturned."""
    a = Obstacle((1.0, 2.0), 1.0, 0.3, 0.0).footprint
    b = Obstacle((1.0, 2.0), 1.0, 0.3, np.pi / 2).footprint
    np.testing.assert_allclose(a, [[0.5, 1.5], [1.5, 1.5], [1.5, 2.5], [0.5, 2.5]])
    np.testing.assert_allclose(sorted(map(tuple, b.round(9))), sorted(map(tuple, a)))
