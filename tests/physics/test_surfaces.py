"""Surface model: parts, optics, the ARRS geometry of seed 000's Fig. 1, the mapping -> model builders, their errors."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from spacecraft_sim.surfaces import (
    ARRS_CYLINDER_LENGTH,
    ARRS_L2,
    ARRS_PANEL_LENGTH,
    ARRS_PANEL_WIDTH,
    ARRS_REFLECTION,
    ARRS_SIDE,
    Cylinder,
    Disk,
    FlatPanel,
    Optics,
    PanelRing,
    SurfaceModelError,
    arrs_surface_model,
    optics_from_dict,
    surface_model_from_dict,
)
from tests.support.facets import tessellate

ARRS_DICT = {
    "name": "ARRS",
    "drag_coefficient": 2.0,
    "optics": {"reflection_coefficient": ARRS_REFLECTION},
    "parts": [
        {"type": "cylinder", "name": "body", "radius": ARRS_SIDE, "length": ARRS_CYLINDER_LENGTH, "sides": 6,
         "axis": [0, 1, 0], "centre": [0, ARRS_L2 - 0.5 * ARRS_CYLINDER_LENGTH, 0]},
        {"type": "panel_ring", "name": "solar_panels", "n": 6,
         "inner_radius": ARRS_SIDE * math.cos(math.pi / 6), "width": ARRS_PANEL_WIDTH,
         "length": ARRS_PANEL_LENGTH, "centre": [0, ARRS_L2, 0], "axis": [0, 1, 0]},
    ],
}


def test_optics_sum_to_one_and_the_papers_coefficient():
    o = Optics.from_reflection_coefficient(0.3)
    assert (o.absorbed, o.specular, o.diffuse) == pytest.approx((0.7, 0.3, 0.0), abs=1e-15)
    with pytest.raises(SurfaceModelError, match="must be 1"):
        Optics(0.5, 0.3, 0.1)
    with pytest.raises(SurfaceModelError, match="optics.specular"):
        Optics(0.8, -0.2, 0.4)
    assert optics_from_dict({"specular": 0.25, "diffuse": 0.25}) == Optics(0.5, 0.25, 0.25)
    assert optics_from_dict({"reflection_coefficient": 0.1}) == Optics.from_reflection_coefficient(0.1)


def test_hexagonal_faces_follow_the_papers_normals():
    """Seed 000's cylinder panels: n_i = cos(pi (i-1)/3) i - sin(pi (i-1)/3) k."""
    g = arrs_surface_model().geometry
    sides = [f for f in g.faces if ".side" in f.name]
    assert len(sides) == 6
    for i, f in enumerate(sides):
        th = math.pi * i / 3
        assert f.normal == pytest.approx([math.cos(th), 0.0, -math.sin(th)], abs=1e-15)
        # the face lies at the apothem 3^(1/2) W / 2 and spans y = -L1 .. L2
        assert float(f.normal @ f.origin) == pytest.approx(math.sqrt(3) / 2 * ARRS_SIDE, rel=1e-14)
        assert f.area == pytest.approx(ARRS_SIDE * ARRS_CYLINDER_LENGTH, rel=1e-14)
    caps = {f.name: f for f in g.faces if ".cap" in f.name}
    assert caps["body.cap+"].normal == pytest.approx([0, 1, 0])
    assert float(caps["body.cap+"].origin[1]) == pytest.approx(ARRS_L2)
    assert caps["body.cap+"].area == pytest.approx(1.5 * math.sqrt(3) * ARRS_SIDE**2, rel=1e-14)


def test_panels_sit_on_the_faces_in_the_plane_of_the_panel_end():
    ring = arrs_surface_model().parts[1]
    ap = math.sqrt(3) / 2 * ARRS_SIDE
    for k in range(6):
        c = ring.panel_corners(k)
        assert np.allclose(c[:, 1], ARRS_L2)
        th = math.pi * k / 3
        radial = np.array([math.cos(th), 0.0, -math.sin(th)])
        assert sorted(np.round(c @ radial, 12)) == pytest.approx([ap, ap, ap + ARRS_PANEL_LENGTH,
                                                                  ap + ARRS_PANEL_LENGTH])
        front = np.cross(c[1] - c[0], c[3] - c[0])
        assert front / np.linalg.norm(front) == pytest.approx([0, 1, 0], abs=1e-15)


def test_tilted_panels_turn_about_their_root_edge():
    ring = PanelRing(0.5, 0.2, 1.0, centre=(0, 0, 0), tilt=math.radians(30))
    c = ring.panel_corners(0)
    assert c[1] - c[0] == pytest.approx([math.cos(math.radians(30)), 0.5, 0.0])
    assert c[0] == pytest.approx([0.5, 0.0, 0.1])


def test_from_dict_builds_the_arrs_model():
    m = surface_model_from_dict(ARRS_DICT)
    ref = arrs_surface_model()
    assert m.drag_coefficient == ref.drag_coefficient
    assert m.total_area == pytest.approx(ref.total_area, rel=1e-14)
    assert [f.name for f in m.geometry.faces] == [f.name for f in ref.geometry.faces]
    for a, b in zip(m.geometry.faces, ref.geometry.faces, strict=True):
        assert np.allclose(a.origin, b.origin) and np.allclose(a.normal, b.normal)
        assert a.optics == b.optics


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["parts"][1].__setitem__("width", -0.2),
         r"parts\[1\]\.width: -0.2 is out of range \(allowed: 0 m < value"),
        (lambda d: d["parts"][1].pop("length"), r"parts\[1\]\.length: missing"),
        (lambda d: d["parts"][0].__setitem__("colour", "red"), r"parts\[0\]\.colour: unknown key"),
        (lambda d: d["parts"][0].__setitem__("type", "sphere"), r"parts\[0\]\.type: unknown part type"),
        (lambda d: d["parts"][0].__setitem__("axis", [0, 1]), r"parts\[0\]\.axis: expected shape \(3,\), got \(2,\)"),
        (lambda d: d["parts"][0].__setitem__("axis", [0, 0, 0]), r"parts\[0\]\.axis: must be a non-zero"),
        (lambda d: d["parts"][0].__setitem__("sides", 2), r"parts\[0\]\.sides"),
        (lambda d: d["parts"][0].__setitem__("optics", {"absorbed": 0.5, "specular": 0.6}), r"parts\[0\]\.optics"),
        (lambda d: d["parts"][1].__setitem__("tilt", 2.0), r"parts\[1\]\.tilt"),
        (lambda d: d.__setitem__("drag_coefficient", 0), r"drag_coefficient: 0 is out of range \(allowed: 0 < value"),
        (lambda d: d.__setitem__("parts", []), r"parts: expected a non-empty list"),
        (lambda d: d.__setitem__("shape", "hex"), r"shape: unknown key"),
    ],
)
def test_from_dict_errors_name_the_field(edit, message):
    d = copy.deepcopy(ARRS_DICT)
    edit(d)
    with pytest.raises(SurfaceModelError, match=message):
        surface_model_from_dict(d)


def test_every_part_type_parses():
    m = surface_model_from_dict({"parts": [
        {"type": "cylinder", "radius": 0.5, "length": 1.0, "optics": {"absorbed": 1.0}},
        {"type": "flat_panel", "width": 0.3, "length": 0.4, "centre": [0, 0, 1.0], "normal": [0, 0, 1],
         "front_optics": {"specular": 0.5}, "two_sided": False},
        {"type": "disk", "radius": 0.2, "centre": [0, 1.0, 0], "normal": [0, 1, 0]},
    ]})
    kinds = [type(p) for p in m.parts]
    assert kinds == [Cylinder, FlatPanel, Disk]
    assert m.parts[1].front_optics == Optics(0.5, 0.5, 0.0)
    faces = [f.name for f in m.geometry.faces]
    assert sum(".back" in f for f in faces) == 1  # the one-sided plate has no back face


@pytest.mark.parametrize("circular", [False, True])
def test_tessellation_covers_every_surface(circular):
    m = arrs_surface_model(circular=circular)
    f = tessellate(m, 20_000)
    assert f.areas.sum() == pytest.approx(m.total_area, rel=1e-12)
    assert 15_000 < len(f) < 30_000
    # first moments of the facets match the compiled faces' (both derived independently from the parts)
    mom_facets = (f.areas[:, None] * f.centres).sum(axis=0)
    mom_faces = sum(fc.area * fc.origin for fc in m.geometry.faces)
    if circular:
        w = m.geometry.walls[0]
        mom_faces = mom_faces + 2 * math.pi * w.radius * (w.y1 - w.y0) * w.bound_centre
    assert mom_facets == pytest.approx(mom_faces, abs=1e-9)


def test_the_arrs_file_is_the_documented_model():
    """scenarios/surfaces/arrs.yaml holds docs/pressure_torques.md's assumed ARRS (its table), the
    panels rooted at the hexagon's apothem W cos(30 deg)."""
    body, panels = arrs_surface_model().parts
    assert (body.sides, body.radius, body.length, body.centre) == (6, 0.8, 1.0, (0.0, 0.0, 0.0))
    assert (panels.n, panels.width, panels.length, panels.centre) == (6, 0.6, 0.81, (0.0, 0.5, 0.0))
    assert panels.inner_radius == pytest.approx(0.8 * math.cos(math.pi / 6), rel=1e-15)
    assert panels.inner_radius + panels.length == pytest.approx(1.50, abs=0.005)  # "to 1.50 m from the axis"
    assert body.optics == panels.front_optics == Optics(0.9, 0.1, 0.0) and panels.back_optics is None
    assert arrs_surface_model().drag_coefficient == 2.0
