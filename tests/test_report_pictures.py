"""The report's pictures (issue 18, part 5): the wire surface as triangles, shaded mode shapes
and von Mises stress clouds with gauges."""
import numpy as np
import pytest

import coilspring as cs
from coilspring.models.flexible import FlexibleModel
from coilspring.models.solid import MeshOptions, SolidModel
from coilspring.report import plots
from coilspring.report.compute import ModelSection, _surface_and_stress
from coilspring.report.surface import surface_triangles

PNG = b"\x89PNG"


def _tet10(corners):
    c = np.asarray(corners, dtype=float)
    edges = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]
    return np.vstack([c] + [0.5 * (c[a] + c[b]) for a, b in edges])


def test_surface_of_one_and_two_tetrahedra():
    one = np.arange(10)[None, :]
    assert surface_triangles(one).shape == (16, 3)  # 4 faces x 4 sub-triangles
    # Two elements sharing the face (0, 1, 2): 6 outer faces.
    two = np.array([[0, 1, 2, 3, 4, 5, 6, 7, 8, 9], [0, 2, 1, 10, 6, 5, 4, 11, 12, 13]])
    tri = surface_triangles(two)
    assert tri.shape == (24, 3)
    assert not {0, 1, 2} in [set(t) for t in tri]


@pytest.fixture(scope="module")
def solid():
    return SolidModel(cs.presets.paper(), mesh=MeshOptions(6, 16))


def test_wire_surface_is_closed(solid):
    tri = surface_triangles(solid.mesh.elements)
    # A closed surface: every edge belongs to exactly two triangles.
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    assert np.all(counts == 2)
    # ... and it holds every node of the lateral surface.
    assert set(solid.mesh.node_sets["surface"]) <= set(np.unique(tri))


def test_pictures_and_stress_clouds(solid):
    flex = FlexibleModel(solid, fmax=300.0)
    sections = []
    for name, model in (("solid", solid), ("flexible", flex)):
        s = ModelSection(name=name, label=name)
        s.modes = model.modes(8) if name == "solid" else model.modes()
        s.mesh = np.asarray(solid.mesh.nodes)
        _surface_and_stress(s, model)
        sections.append(s)
    sol, fl = sections
    assert set(sol.gauges) == set(fl.gauges) and len(fl.gauges) == 3
    static = next(v for k, v in fl.stress_clouds.items() if k.startswith("static"))
    # The flexible model carries static stress exactly: its cloud is the solid model's.
    np.testing.assert_allclose(static, next(iter(sol.stress_clouds.values())), rtol=1e-7,
                               atol=1e-7 * static.max())
    resonance = next(v for k, v in fl.stress_clouds.items() if k.startswith("first resonance"))
    # Loss factor 0.01: at resonance the stress per mm of seat motion is far above the static one.
    assert resonance.max() > 10 * static.max()
    for s in sections:
        assert plots.mesh_and_modes_chart(s).startswith(PNG)
        assert plots.stress_cloud_chart(s).startswith(PNG)
