import numpy as np
import pytest

from simgen.humanoid.bodies.lofted.loft import limb, loft, mesh_volume


def _edges_closed(faces: np.ndarray, vertices: np.ndarray) -> bool:
    # closed up to the duplicated texture seam: merge coincident vertices, then every edge has 2 faces
    _, inv = np.unique(np.round(vertices, 9), axis=0, return_inverse=True)
    f = inv.reshape(-1)[faces]
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    edges = edges[edges[:, 0] != edges[:, 1]]
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


@pytest.mark.parametrize("axis", ["z", "-z", "x"])
def test_loft_of_a_cylinder_is_closed_with_outward_faces(axis):
    rings = np.array([(0.0, 0.1, 0.1, 0.0, 0.0), (1.0, 0.1, 0.1, 0.0, 0.0)])
    m = loft(rings, axis=axis, n_around=64)
    assert _edges_closed(m.faces, m.vertices)
    assert mesh_volume(m) == pytest.approx(np.pi * 0.01 * 1.0, rel=0.01)
    assert m.texcoords.shape == (len(m.vertices), 2)
    assert m.texcoords.min() >= 0.0 and m.texcoords.max() <= 1.0


def test_limb_hangs_down_from_its_joint():
    m = limb(0.3, 0.05, 0.03)
    assert mesh_volume(m) > 0
    assert m.vertices[:, 2].max() == pytest.approx(0.05 * np.sqrt(1 - 0.42**2), rel=1e-6)
    assert m.vertices[:, 2].min() < -0.3
    assert np.abs(m.vertices[:, :2]).max() <= 0.05 + 1e-9


def test_bad_input_raises():
    with pytest.raises(ValueError, match="strictly increasing"):
        loft(np.array([(1.0, 0.1, 0.1, 0, 0), (0.0, 0.1, 0.1, 0, 0)]))
    with pytest.raises(ValueError, match="axis"):
        loft(np.array([(0.0, 0.1, 0.1, 0, 0), (1.0, 0.1, 0.1, 0, 0)]), axis="y")
    with pytest.raises(ValueError, match="positive"):
        limb(-0.1, 0.05, 0.03)
