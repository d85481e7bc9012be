"""Rig meshes checked from the written STL files against analytic values."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from geometry.build import build_rig
from geometry.meshing import read_stl, surface_area, triangle_normals
from geometry.passages import connected_components, measure_passages
from geometry.rig import GeometryError, RigParameters
from postprocess.case import read_geometry
from tests.conftest import REPO, run_deck
from tests.liggghts_plugin import heat_decks as hd

ANGLES = [0, 15, 30, 45, 60, 75, 90]
MM = 1e-3


@pytest.fixture(scope="module")
def rigs(tmp_path_factory):
    root = tmp_path_factory.mktemp("rigs")
    out = {}
    for a in ANGLES:
        build_rig(RigParameters(blade_angle=a), root / f"a{a}")
        out[a] = root / f"a{a}"
    return out


@pytest.mark.parametrize("angle", ANGLES)
def test_passages_match_conventions(rigs, angle):
    got = measure_passages(rigs[angle])
    beta = math.radians(angle)
    # conventions.md 1, with s = 67.5, B = 10, L = 60, t = 57.5 mm
    b = (67.5 - 10 - 50 * math.sin(beta)) * MM
    t = (57.5 - 5 - 25 * math.sin(beta)) * MM
    for gap in got.between_blades:
        assert gap == pytest.approx(b, abs=0.2 * MM)
    assert got.inner == pytest.approx(t, abs=0.2 * MM)
    assert got.outer == pytest.approx(t, abs=0.2 * MM)


def test_paper_passage_values(rigs):
    """Section 3 of the paper: 57.5/52.5 mm at 0 deg, 7.5/27.5 mm at 90 deg."""
    p0, p90 = measure_passages(rigs[0]), measure_passages(rigs[90])
    assert min(p0.between_blades) == pytest.approx(57.5 * MM, abs=0.2 * MM)
    assert p0.inner == pytest.approx(52.5 * MM, abs=0.2 * MM)
    assert min(p90.between_blades) == pytest.approx(7.5 * MM, abs=0.2 * MM)
    assert p90.outer == pytest.approx(27.5 * MM, abs=0.2 * MM)


def radius_xy(p):
    return np.hypot(p[:, 0], p[:, 1])


def test_lid_at_wall_top_facing_down(rigs):
    p, t = read_stl(rigs[0] / "lid.stl")
    assert np.allclose(p[:, 2], 0.150)
    assert surface_area(p, t) == pytest.approx(math.pi * (0.275 ** 2 - 0.025 ** 2), rel=1e-3)
    assert np.all(triangle_normals(p, t)[:, 2] < 0)


def test_floor_area_extent_normals(rigs):
    p, t = read_stl(rigs[0] / "floor.stl")
    assert surface_area(p, t) == pytest.approx(math.pi * (0.275 ** 2 - 0.025 ** 2), rel=1e-3)
    assert len(t) < 2000                                  # flat: coarse triangles
    assert np.allclose(p[:, 2], 0.0)
    assert radius_xy(p).max() == pytest.approx(0.275, abs=1e-9)
    assert radius_xy(p).min() == pytest.approx(0.025, abs=1e-9)
    assert np.all(triangle_normals(p, t)[:, 2] > 0)


@pytest.mark.parametrize("name,radius,z0,z1,outward", [
    ("shaft.stl", 0.025, 0.0, 0.150, True),
    ("wall_zone1.stl", 0.275, 0.0, 0.020, False),
    ("wall_zone2.stl", 0.275, 0.020, 0.040, False),
    ("wall_zone3.stl", 0.275, 0.040, 0.060, False),
    ("wall_zone4.stl", 0.275, 0.060, 0.150, False),
])
def test_cylinders(rigs, name, radius, z0, z1, outward):
    p, t = read_stl(rigs[0] / name)
    assert np.allclose(radius_xy(p), radius, atol=1e-9)       # vertices on the surface
    assert p[:, 2].min() == pytest.approx(z0, abs=1e-9)
    assert p[:, 2].max() == pytest.approx(z1, abs=1e-9)
    # inscribed polygon: perimeter short by ~ tol/(3 R) < tol/R
    tol = RigParameters().chordal_tolerance
    assert surface_area(p, t) == pytest.approx(2 * math.pi * radius * (z1 - z0), rel=tol / radius)
    assert surface_area(p, t) < 2 * math.pi * radius * (z1 - z0)
    # chordal tolerance: facet midpoints stay within 0.1 mm of the cylinder
    mids = p[t].mean(axis=1)
    assert np.max(radius - radius_xy(mids)) < RigParameters().chordal_tolerance
    c = mids.copy()
    c[:, 2] = 0
    dots = np.einsum("ij,ij->i", triangle_normals(p, t), c)
    assert np.all(dots > 0) if outward else np.all(dots < 0)


@pytest.mark.parametrize("angle", [0, 45, 90])
def test_blades_closed_outward_volume(rigs, angle):
    p, t = read_stl(rigs[angle] / "blades.stl")
    comps = connected_components(t, len(p))
    assert len(comps) == 3
    # signed volume (divergence theorem) of outward-oriented closed surfaces
    a, b, c = (p[t[:, k]] for k in range(3))
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    stadium = (0.050 * 0.010 + math.pi * 0.005 ** 2) * 0.060
    assert volume == pytest.approx(3 * stadium, rel=5e-3)   # chords on the caps
    lateral = (2 * 0.050 + 2 * math.pi * 0.005) * 0.060
    assert surface_area(p, t) == pytest.approx(3 * (lateral + 2 * stadium / 0.060), rel=5e-3)
    assert p[:, 2].min() == pytest.approx(0.002, abs=1e-9)
    assert p[:, 2].max() == pytest.approx(0.062, abs=1e-9)
    # every edge shared by exactly two triangles: closed, no duplicates
    edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)


@pytest.mark.parametrize("sense,r_in,r_out", [("inward", 0.025 + 0.03, 0.275),
                                               ("outward", 0.025, 0.275 - 0.03)])
def test_fed_floor_opening_outlet_and_charge_region(tmp_path, sense, r_in, r_out):
    """A 30 mm opening at the shaft (inward conveying) or the rim (outward):
    the floor's annulus, the outlet below, the charge region over the other
    end of the floor, inside the wall and above the blades."""
    rig = RigParameters(blade_angle=45, inclination=sense, discharge_gap=0.03)
    build_rig(rig, tmp_path)
    p, t = read_stl(tmp_path / "floor.stl")
    assert surface_area(p, t) == pytest.approx(math.pi * (r_out ** 2 - r_in ** 2), rel=1e-3)
    assert radius_xy(p).min() == pytest.approx(r_in, abs=1e-9)
    assert radius_xy(p).max() == pytest.approx(r_out, abs=1e-9)
    q, u = read_stl(tmp_path / "outlet.stl")
    assert np.allclose(q[:, 2], -0.05) and surface_area(q, u) == pytest.approx(0.55 ** 2)
    x0, x1, y0, y1, z0, z1 = rig.feed_box()
    corners = np.hypot([x0, x1], [y1, y1])
    assert corners.max() < 0.275 and z0 > 0.062 and z1 <= 0.150 and x1 < 0
    far = r_out if sense == "inward" else r_in     # charged at the end away from the opening
    assert np.abs(np.hypot((x0 + x1) / 2, 0) - far) < 0.03
    walls = (tmp_path / "walls.in").read_text()
    assert "variable fed index 1" in walls and "variable outlet_z index -0.05" in walls
    with pytest.raises(GeometryError, match="parameter 'discharge_gap' must be < the room"):
        RigParameters(blade_angle=45, inclination=sense, discharge_gap=0.06).validate()


def test_batch_floor_has_no_outlet(rigs):
    assert not (rigs[0] / "outlet.stl").exists()
    assert "fed" not in (rigs[0] / "walls.in").read_text()


def test_inclination_sense(tmp_path):
    """inward: the trailing (+y) end of a blade is its inner (smaller r) end."""
    for sense, inner_is_trailing in (("inward", True), ("outward", False)):
        build_rig(RigParameters(blade_angle=45, inclination=sense), tmp_path / sense)
        p, t = read_stl(tmp_path / sense / "blades.stl")
        comp = sorted(connected_components(t, len(p)), key=lambda c: p[c, 0].mean())[0]
        q = p[comp]
        trailing = q[q[:, 1] > q[:, 1].mean()]
        leading = q[q[:, 1] < q[:, 1].mean()]
        assert (trailing[:, 0].mean() < leading[:, 0].mean()) == inner_is_trailing


def test_metadata_records_parameters(rigs):
    meta = read_geometry(rigs[30])
    assert meta["parameters"]["blade_angle"] == 30
    assert meta["parameters"]["chordal_tolerance"] == RigParameters().chordal_tolerance
    assert meta["derived"]["blade_centres"] == pytest.approx([0.0825, 0.150, 0.2175])
    assert set(meta["files"]) == {"floor.stl", "shaft.stl", "blades.stl", "wall_zone1.stl",
                                  "wall_zone2.stl", "wall_zone3.stl", "wall_zone4.stl", "lid.stl"}


def test_analytic_walls_match_the_meshes(rigs):
    """walls.in: the primitive walls of the fast deck where the meshes are."""
    values = {}
    for line in (rigs[30] / "walls.in").read_text().splitlines():
        words = line.split()
        if words[:1] == ["variable"]:
            assert words[2] == "index"
            values[words[1]] = float(words[3])
    rig = RigParameters(blade_angle=30)
    p, _ = read_stl(rigs[30] / "wall_zone1.stl")
    assert values["floor_radius"] == pytest.approx(np.hypot(p[:, 0], p[:, 1]).max(), abs=1e-9)
    p, _ = read_stl(rigs[30] / "shaft.stl")
    assert values["shaft_radius"] == pytest.approx(np.hypot(p[:, 0], p[:, 1]).max(), abs=1e-9)
    p, _ = read_stl(rigs[30] / "lid.stl")
    assert values["lid_height"] == pytest.approx(p[:, 2].mean(), abs=1e-12)
    p, _ = read_stl(rigs[30] / "floor.stl")
    assert values["floor_height"] == pytest.approx(p[:, 2].mean(), abs=1e-12)
    assert values["zone_count"] == 4
    for k in (1, 2, 3):
        p, _ = read_stl(rigs[30] / f"wall_zone{k}.stl")
        assert values[f"zone_limit{k}"] == pytest.approx(p[:, 2].max(), abs=1e-12)
    assert values["zone_limit1"] == rig.zone_heights[0]


def test_blade_flat_faces_are_two_triangles(rigs):
    """Only the rounded ends are subdivided: 8 chords per half circle at the
    0.1 mm tolerance (2 triangles each), 2 flat sides, 2 caps of 16."""
    for angle in ANGLES:
        _, t = read_stl(rigs[angle] / "blades.stl")
        assert len(t) == 3 * (2 * 8 * 2 + 2 * 2 + 2 * 16)


@pytest.mark.parametrize("angle", [0, 45, 90])
def test_blade_end_facets_are_the_half_cylinders(rigs, angle):
    """The wall_facets file of the rounded ends (read back from blades.stl, the
    order LIGGGHTS numbers the facets in): 8 chords of 2 triangles per end,
    every vertex at B/2 from an end's axis, the area of the chord polygons'
    sides (8 chords of 2 R sin(pi/16) per half circle, 60 mm high)."""
    p, t = read_stl(rigs[angle] / "blades.stl")
    lines = [ln.split("#")[0].split() for ln in (rigs[angle] / "blade_ends.facets").read_text().splitlines()]
    lines = [ln for ln in lines if ln]
    assert lines[0] == ["mesh", "blades"]
    assert lines[1] == ["radius", "0.005"]
    assert lines[2] == ["triangles", str(len(t))]
    assert lines[3] == ["facets"]
    facets = np.array([int(w) for ln in lines[4:] for w in ln])
    assert len(facets) == 3 * 2 * 8 * 2 and len(set(facets)) == len(facets)
    n = triangle_normals(p, t[facets])
    assert np.all(np.abs(n[:, 2]) < 1e-12)
    chords = 3 * 2 * 8 * 2 * 0.005 * math.sin(math.pi / 16) * 0.060
    assert 0.5 * np.linalg.norm(n, axis=1).sum() == pytest.approx(chords, rel=1e-9)
    rest = np.setdiff1d(np.arange(len(t)), facets)
    n_rest = triangle_normals(p, t[rest])
    flat_sides = np.abs(n_rest[:, 2]) < 1e-12 * np.linalg.norm(n_rest, axis=1)
    assert flat_sides.sum() == 3 * 2 * 2                      # the blades' flat faces


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "geometry", *args], cwd=cwd or REPO,
                          capture_output=True, text=True)


@pytest.mark.parametrize("args,message", [
    (["--angle", "95"], "parameter 'blade_angle' must be in [0, 90]; got 95.0 deg"),
    (["--angle", "-1"], "parameter 'blade_angle' must be in [0, 90]"),
    (["--angle", "90", "--wall-spacing", "0.03"], "the inner blade cuts the shaft"),
    (["--angle", "0", "--blade-spacing", "0.1"], "the outer blade cuts the outer wall"),
    (["--angle", "30", "--blade-thickness", "0"], "parameter 'blade_thickness' must be > 0"),
    (["--angle", "30", "--floor-diameter", "-0.5"], "parameter 'floor_diameter' must be > 0"),
])
def test_bad_input_writes_nothing(tmp_path, args, message):
    out = tmp_path / "out"
    proc = cli(*args, "--out", str(out))
    assert proc.returncode == 1
    assert message in proc.stderr
    assert not out.exists()


def test_help_lists_parameters_with_units():
    proc = cli("--help")
    assert proc.returncode == 0
    for flag in ("--floor-diameter", "--blade-length", "--zone-heights", "--inclination",
                 "--chordal-tolerance", "--png"):
        assert flag in proc.stdout
    assert "[m] (default: 0.55)" in proc.stdout


def test_png_top_view(tmp_path):
    png = tmp_path / "top.png"
    proc = cli("--angle", "45", "--out", str(tmp_path / "g"), "--png", str(png))
    assert proc.returncode == 0, proc.stderr
    from PIL import Image
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    blade_blue = (b > r + 40) & (b > g + 30)            # shaded blade colour
    assert blade_blue.sum() > 500                       # the blades are drawn


LOAD_DECK = hd.header(box="-0.28 0.28 -0.28 0.28 -0.005 0.16", dt=3e-5).replace("{", "{{").replace("}", "}}") + """
fix floor all mesh/surface file {g}/floor.stl type 2
fix shaft all mesh/surface file {g}/shaft.stl type 4
fix blades all mesh/surface file {g}/blades.stl type 4
fix z1 all mesh/surface file {g}/wall_zone1.stl type 3
fix z2 all mesh/surface file {g}/wall_zone2.stl type 3
fix z3 all mesh/surface file {g}/wall_zone3.stl type 3
fix z4 all mesh/surface file {g}/wall_zone4.stl type 3
fix lid all mesh/surface file {g}/lid.stl type 3
fix walls all wall/gran model hooke/stiffness tangential history rolling_friction cdt mesh n_meshes 8 meshes floor shaft blades z1 z2 z3 z4 lid absolute_damping on
fix rot all move/mesh mesh blades rotate origin 0 0 0 axis 0 0 -1 period 7.5
run 50
"""


@pytest.mark.parametrize("angle", ANGLES)
def test_meshes_load_in_liggghts(rigs, tmp_path, angle):
    deck = LOAD_DECK.format(g=rigs[angle])
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output[-2000:]
    assert run.output.count("successful") == 8
    assert "ERROR" not in run.output
    assert "WARNING: Mesh" not in run.output


def test_several_arms(tmp_path):
    """arm_count 3 (larger floors): three copies of the arm, 120 deg
    apart: nine closed blades of the single arm's total volume three times,
    each copy the first turned about the axis; passages measured on the first
    arm as for one; too many arms for the inner blades are refused."""
    one, three = tmp_path / "one", tmp_path / "three"
    build_rig(RigParameters(blade_angle=45), one)
    build_rig(RigParameters(blade_angle=45, arm_count=3), three)
    p1, t1 = read_stl(one / "blades.stl")
    p3, t3 = read_stl(three / "blades.stl")

    def volume(p, t):
        a, b, c = (p[t[:, k]] for k in range(3))
        return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    comps = connected_components(t3, len(p3))
    assert len(comps) == 9
    assert volume(p3, t3) == pytest.approx(3 * volume(p1, t1), rel=1e-9)
    centres = np.array(sorted((round(math.degrees(math.atan2(p3[c, 1].mean(), p3[c, 0].mean()))) % 360,
                               round(float(np.hypot(p3[c, 0].mean(), p3[c, 1].mean())), 4))
                              for c in comps))
    assert sorted(set(centres[:, 0])) == [0, 120, 240]
    assert sorted(set(centres[:, 1])) == pytest.approx([0.0825, 0.150, 0.2175], abs=2e-4)
    a, b = measure_passages(one), measure_passages(three)
    assert b.inner == pytest.approx(a.inner) and b.between_blades == pytest.approx(a.between_blades)
    with pytest.raises(GeometryError, match="arm_count"):
        RigParameters(arm_count=12).validate()
