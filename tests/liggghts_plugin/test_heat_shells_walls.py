"""fix heat/shells with LIGGGHTS' primitive walls: the same heat as from a
mesh, zones by height, eq. 7 with the wall's curvature, the ledger per wall."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cases import parameters as p
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd
from tests.liggghts_plugin.test_heat_shells_physics import shells_from_dump

R = hd.PARTICLE_RADIUS
M = p.sphere_mass()
FLOOR, OUTER = p.ATOM_TYPES["floor"], p.ATOM_TYPES["outer_wall"]
T0 = p.PARTICLE_INITIAL_TEMPERATURE
HEAT = f"initial_temperature {T0} gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY}"
MODEL = "model hooke/stiffness tangential history rolling_friction cdt"


def primitive(fix_id: str, atom_type: int, wall: str, group: str = "all") -> str:
    return (f"fix {fix_id} {group} wall/gran {MODEL} primitive type {atom_type} {wall} "
            f"absolute_damping on\n")


def conductance(F_n: float, wall: p.Material, R_w: float = 0.0) -> tuple[float, float]:
    """(H_c, H_g) of eqs. 4-11 with r_eff of eq. 7 for a wall of signed
    radius R_w (0 flat, > 0 convex, < 0 concave), written anew."""
    r = 2 * R if R_w == 0 else 2 * R * R_w / (R + R_w)
    E = 2 * p.POM.youngs_modulus * wall.youngs_modulus / (p.POM.youngs_modulus + wall.youngs_modulus)
    a = (3 * (1 - p.POM.poissons_ratio ** 2) * F_n * r / (2 * E)) ** (1 / 3)
    lam = 2 * p.POM.thermal_conductivity * wall.thermal_conductivity / (
        p.POM.thermal_conductivity + wall.thermal_conductivity)
    area = 2 * math.pi * r * r * (1 - 0.5 * (a / r) ** 2)
    length = r * r * (1 - math.pi / 4) / (r - a)
    return 2 * lam * a, p.AIR_THERMAL_CONDUCTIVITY * area / length


def test_sphere_on_primitive_floor_equals_mesh_floor(tmp_path):
    """A sphere resting on the floor: the plane gives the mesh's shells (<= 1e-6 K)."""
    k_n = p.pair_spring_dashpot(1, FLOOR).k_n
    z0 = R - M * p.GRAVITY / k_n
    floors = {
        "mesh": (hd.mesh_wall("floor", "floor.stl", FLOOR, p.FLOOR_TEMPERATURE)
                 + hd.wall_gran(["floor"]), ""),
        "plane": (primitive("floor", FLOOR, "zplane 0.0"),
                  f"wall_temperature floor {p.FLOOR_TEMPERATURE}"),
    }
    shells = {}
    for name, (walls, keywords) in floors.items():
        wd = tmp_path / name
        wd.mkdir()
        hd.write_rectangle_stl(wd / "floor.stl", -0.05, 0.05, -0.05, 0.05, nx=3)
        deck = hd.header(dt=0.01) + walls + f"""
create_atoms 1 single 0.013 -0.021 {z0:.12g} units box
set atom 1 diameter {2 * R} density {p.POM.density}
fix heat all heat/shells {HEAT} every 10 {keywords}
dump d all custom 6000 shells.dump id {hd.shell_columns('heat', p.SHELLS)}
dump_modify d format {hd.precise_format(p.SHELLS)}
run 60000
"""
        run = run_deck(deck, wd)
        assert run.returncode == 0, run.output
        shells[name] = shells_from_dump(wd / "shells.dump", "heat", p.SHELLS)[1]
    assert shells["plane"][-1, -1] - T0 > 20.0          # it really heated
    assert np.max(np.abs(shells["plane"] - shells["mesh"])) <= 1e-6


# Four spheres pressed against the inside of a cylinder of radius R_W, one in
# each zone of the zone table ZONES (temperature, upper edge), and one outside
# a convex shaft: every flow at the first thermal update against eqs. 3-11.
R_W, R_SHAFT, OVERLAP = 0.1, 0.025, 2e-6
ZONES = [(338.15, 0.02), (328.15, 0.04), (318.15, 0.06), (308.15, None)]
HEIGHTS = [0.012, 0.03, 0.05, 0.09]   # one sphere per zone


def zone_deck(extra_keywords: str = "", shaft_curvature: str = f"{R_SHAFT}",
              walls_fix: bool = False) -> str:
    """walls_fix: the wall keywords on a fix heat/walls instead of fix heat/shells."""
    table = " ".join(f"{t} {z}" if z is not None else f"{t}" for t, z in ZONES)
    atoms = "\n".join(
        f"create_atoms 1 single {(R_W - R + OVERLAP) * math.cos(k):.12g} "
        f"{(R_W - R + OVERLAP) * math.sin(k):.12g} {z} units box"
        for k, z in enumerate(HEIGHTS))
    return hd.header(box="-0.12 0.12 -0.12 0.12 -0.01 0.12", dt=1e-3) + \
        primitive("outer", OUTER, f"zcylinder {R_W} 0 0") + \
        primitive("shaft", OUTER, f"zcylinder {R_SHAFT} 0 0") + f"""
{atoms}
create_atoms 1 single {-(R_SHAFT + R - OVERLAP):.12g} 0 0.05 units box
set group all diameter {2 * R} density {p.POM.density}
{"fix wall_heat all heat/walls" if walls_fix else "fix heat all heat/shells " + HEAT + " every 1"} &
    wall_zones outer 4 {table} &
    wall_temperature shaft 313.15 wall_curvature shaft {shaft_curvature} {extra_keywords}
{"fix heat all heat/shells " + HEAT + " every 1" if walls_fix else ""}
variable closure equal f_heat[11]   # 5 walls, then the ledger: closure is its 6th column
thermo_style custom step f_heat[1] f_heat[2] f_heat[3] f_heat[4] f_heat[5] v_closure
thermo_modify format float %.12g
dump d all custom 1 flows.dump id {" ".join(f"f_heat_flows[{k}]" for k in range(1, 11))}
dump_modify d format {hd.precise_format(10)} sort id
run 1
"""


@pytest.mark.parametrize("walls_fix", [False, True])
def test_zones_curvature_and_ledger_of_primitive_walls(tmp_path, walls_fix):
    run = run_deck(zone_deck(walls_fix=walls_fix), tmp_path)
    assert run.returncode == 0, run.output
    flows = read_dump(tmp_path / "flows.dump")[-1]
    k_n = p.pair_spring_dashpot(1, OUTER).k_n
    F_n = k_n * OVERLAP
    # zone k of the outer cylinder (concave, R_w = -R_W) is wall k (walls: zones 1-4, shaft)
    for atom, (T_zone, _) in enumerate(ZONES):
        Hc, Hg = conductance(F_n, p.STEEL, -R_W)
        for wall in range(5):
            solid = flows[f"f_heat_flows[{2 * wall + 1}]"][atom]
            gas = flows[f"f_heat_flows[{2 * wall + 2}]"][atom]
            if wall == atom:
                assert solid == pytest.approx(Hc * (T_zone - T0), rel=1e-4)
                assert gas == pytest.approx(Hg * (T_zone - T0), rel=1e-4)
            else:
                assert solid == gas == 0.0
    # the shaft from outside, convex: r_eff = 2 r R_s / (r + R_s) = 14.3 mm
    Hc, Hg = conductance(F_n, p.STEEL, R_SHAFT)
    assert flows["f_heat_flows[10]"][4] == pytest.approx(Hg * (313.15 - T0), rel=1e-4)
    flat = conductance(F_n, p.STEEL)[1]
    assert flat / Hg > 1.3                   # the flat form would overstate H_g
    # ledger: one entry per wall, closing
    row = run.thermo_rows()[-1]
    dt = 1e-3
    assert row[1] == pytest.approx(sum(conductance(F_n, p.STEEL, -R_W)) * (ZONES[0][0] - T0) * dt,
                                   rel=1e-4)
    assert all(e > 0 for e in row[1:6])
    assert abs(row[6]) < 1e-12


@pytest.mark.parametrize("name,keywords,message", [
    ("curvature sign", ("", f"-{R_SHAFT}"),
     "particle 5 touches primitive cylinder 'shaft' from the outside, but its curvature "
     "is concave (radius -0.025 m); give wall_curvature shaft 0.025"),
    ("curvature radius", ("", "0.03"),
     "primitive cylinder 'shaft' has radius 0.025 m; got 0.03"),
    ("unknown wall", ("wall_temperature floor 343.15", f"{R_SHAFT}"),
     "no primitive fix wall/gran 'floor' defined before this fix (primitive walls: outer shaft)"),
    ("unknown curvature wall", ("wall_curvature zone9 -0.1", f"{R_SHAFT}"),
     "keyword wall_curvature: no wall 'zone9' (meshes: none; primitive walls: outer shaft)"),
    ("table twice", ("wall_temperature outer 330", f"{R_SHAFT}"),
     "wall 'outer' has a temperature table twice"),
])
def test_primitive_wall_errors(tmp_path, name, keywords, message):
    extra, shaft = keywords
    run = run_deck(zone_deck(extra, shaft), tmp_path)
    assert run.returncode != 0
    assert message in run.output


def test_wall_data_given_once(tmp_path):
    """A wall's data in fix heat/walls and again in fix heat/shells is refused."""
    deck = zone_deck(walls_fix=True).replace(
        f"fix heat all heat/shells {HEAT} every 1",
        f"fix heat all heat/shells {HEAT} every 1 wall_temperature outer 300")
    run = run_deck(deck, tmp_path)
    assert run.returncode != 0
    assert ("wall 'outer' has a temperature table twice (again in fix heat/walls 'wall_heat'"
            in run.output)
    run = run_deck(hd.header() + "fix wall_heat all heat/walls\n", tmp_path / "empty")
    assert "needs at least one wall keyword" in run.output


def test_zone_table_and_concave_radius_checked(tmp_path):
    bad_limits = zone_deck().replace("wall_zones outer 4 338.15 0.02 328.15 0.04",
                                     "wall_zones outer 4 338.15 0.04 328.15 0.02")
    run = run_deck(bad_limits, tmp_path / "limits")
    assert "keyword 'wall_zones' must be zone limits [m] increasing bottom up, got '0.02'" in run.output
    (tmp_path / "mesh").mkdir()
    hd.write_rectangle_stl(tmp_path / "mesh" / "floor.stl", -0.05, 0.05, -0.05, 0.05)
    deck = hd.header() + hd.mesh_wall("floor", "floor.stl", FLOOR, p.FLOOR_TEMPERATURE) + \
        hd.wall_gran(["floor"]) + f"""
create_atoms 1 single 0 0 0.02 units box
set atom 1 diameter {2 * R} density {p.POM.density}
fix heat all heat/shells {HEAT} wall_curvature floor -0.005
run 10
"""
    run = run_deck(deck, tmp_path / "mesh")
    assert ("wall 'floor' is concave with radius 0.005 m, not larger than the largest "
            "particle radius 0.01 m") in run.output
    mesh_named = deck.replace("wall_curvature floor -0.005", "wall_temperature walls 300")
    run = run_deck(mesh_named, tmp_path / "mesh")
    assert "'walls' is a mesh wall; a mesh gets its temperature from fix mesh/surface" in run.output


def test_replay_keeps_the_wall_curvature(tmp_path):
    """Recorded with curved primitive walls, the replay is the coupled run;
    hearth-replay --flat-walls gives the shaft sphere the flat form's heat."""
    deck = zone_deck().replace(f"fix heat all heat/shells {HEAT} every 1",
                               f"fix heat all heat/shells {HEAT} every 10 record rec 0 200")
    deck = deck.replace("run 1\n", f"""dump s all custom 200 shells.*.dump id {hd.shell_columns('heat', p.SHELLS)}
dump_modify s format {hd.precise_format(p.SHELLS)} sort id
run 200
""")
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    coupled = shells_of(tmp_path / "shells.200.dump")
    results = replay_curved_and_flat(tmp_path, "yes")
    assert np.max(np.abs(results["curved"] - coupled)) < 1e-9
    # the shaft sphere (id 5): energy gained scales with H (first order in 0.2 s)
    F_n = p.pair_spring_dashpot(1, OUTER).k_n * OVERLAP
    ratio = sum(conductance(F_n, p.STEEL)) / sum(conductance(F_n, p.STEEL, R_SHAFT))
    gain = {k: v[4, -1] - T0 for k, v in results.items()}
    assert gain["flat"] / gain["curved"] == pytest.approx(ratio, rel=2e-3)


def replay_curved_and_flat(tmp_path, flat: str, until: int = 200) -> dict[str, np.ndarray]:
    """The shells at step ``until`` of hearth-replay on tmp_path/rec.*, as
    recorded ("curved") and with --flat-walls FLAT ("flat")."""
    from tests.liggghts_plugin.test_replay import replay
    results = {}
    for name, extra in (("curved", []), ("flat", ["--flat-walls", flat])):
        out = tmp_path / name
        (out / "dump").mkdir(parents=True)
        res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                     "--until", until, "--out", out, "--dump-every", until, *extra)
        assert res.returncode == 0, res.stdout + res.stderr
        results[name] = shells_of(out / "dump" / f"particles.{until}.txt")
    return results


def shells_of(path) -> np.ndarray:
    f = read_dump(path)[-1].sorted_by_id()
    return np.column_stack([f[f"f_heat_shells[{k}]"] for k in range(1, p.SHELLS + 1)])


# Two spheres resting on a mesh floor of two quads (triangles 0-1 at x < 0,
# 2-3 at x > 0): the facets of the second quad are a facet group of radius
# R_FACETS (keyword wall_facets), convex like a blade's rounded end.
R_FACETS = 0.005
FACET_ATOMS = [(-0.025, -0.02), (0.025, 0.02)]    # inside triangles 0 and 3 (2 ranks: apart)


def facets_file(path, facets="2 3", radius=f"{R_FACETS}", mesh="floor", triangles="4") -> str:
    path.write_text(f"# a test group\nmesh {mesh}\nradius {radius}\ntriangles {triangles}\n"
                    f"facets\n{facets}\n")
    return str(path)


def facet_deck(wd, keywords: str, every: int = 1, steps: int = 2, record: str = "") -> str:
    """steps: a mesh's contacts are in its contact history from the second step."""
    hd.write_rectangle_stl(wd / "floor.stl", -0.05, 0.05, -0.05, 0.05, nx=2)
    z0 = R - M * p.GRAVITY / p.pair_spring_dashpot(1, FLOOR).k_n     # at rest on the floor
    atoms = "\n".join(f"create_atoms 1 single {x} {y} {z0:.12g} units box" for x, y in FACET_ATOMS)
    return hd.header(dt=1e-3) + hd.mesh_wall("floor", "floor.stl", FLOOR, p.FLOOR_TEMPERATURE) + \
        hd.wall_gran(["floor"]) + f"""
{atoms}
set group all diameter {2 * R} density {p.POM.density}
fix heat all heat/shells {HEAT} every {every} {keywords} {record}
thermo_style custom step f_heat[1]
thermo_modify format float %.12g
dump d all custom {steps} flows.dump id f_heat_flows[1] f_heat_flows[2]
dump_modify d format {hd.precise_format(2)} sort id
dump s all custom {steps} shells.*.dump id {hd.shell_columns('heat', p.SHELLS)}
dump_modify s format {hd.precise_format(p.SHELLS)} sort id
run {steps}
"""


def test_facet_group_takes_its_own_radius(tmp_path):
    """The sphere on the group's facets gets H_c and H_g of eq. 7 with the
    group's radius, the other the flat mesh's; both count to the one wall."""
    group = facets_file(tmp_path / "ends.facets")
    run = run_deck(facet_deck(tmp_path, f"wall_facets {group}"), tmp_path)
    assert run.returncode == 0, run.output
    flows = read_dump(tmp_path / "flows.dump")[-1].sorted_by_id()
    F_n = M * p.GRAVITY
    dT = p.FLOOR_TEMPERATURE - T0
    for atom, R_w in ((0, 0.0), (1, R_FACETS)):
        Hc, Hg = conductance(F_n, p.ALUMINIUM, R_w)
        assert flows["f_heat_flows[1]"][atom] == pytest.approx(Hc * dT, rel=1e-4)
        assert flows["f_heat_flows[2]"][atom] == pytest.approx(Hg * dT, rel=1e-4)
    # r_eff = 2 r R/(r + R) = 6.7 mm against 20 mm: H_g well below the flat form
    assert flows["f_heat_flows[2]"][1] < 0.5 * flows["f_heat_flows[2]"][0]
    # the same deck without the group (none): both spheres flat
    (tmp_path / "none").mkdir()
    run = run_deck(facet_deck(tmp_path / "none", "wall_facets none"), tmp_path / "none")
    assert run.returncode == 0, run.output
    flat = read_dump(tmp_path / "none" / "flows.dump")[-1].sorted_by_id()
    assert flat["f_heat_flows[2]"][1] == pytest.approx(flat["f_heat_flows[2]"][0], rel=1e-9)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_facet_group_kept_across_an_init_and_on_two_ranks(tmp_path, nprocs):
    """An init without a setup (write_restart, then run ... pre no) keeps the
    facet lookups; two ranks (the spheres on different ranks, the recording
    gathered) record the same groups and the same heat as one."""
    group = facets_file(tmp_path / "ends.facets")
    deck = facet_deck(tmp_path, f"wall_facets {group}", every=10, steps=200,
                      record="record rec 0 400").replace("run 200\n", """run 200
write_restart mid.restart
run 200 pre no
""")
    run = run_deck(deck, tmp_path, nprocs=nprocs)
    assert run.returncode == 0, run.output
    if nprocs == 2:         # LIGGGHTS cuts across y: one sphere on each rank
        assert "1 by 2 by 1 MPI processor grid" in run.output
    shells = shells_of(tmp_path / "shells.400.dump")
    gain = shells[:, -1] - T0
    F_n = M * p.GRAVITY
    ratio = sum(conductance(F_n, p.ALUMINIUM)) / sum(conductance(F_n, p.ALUMINIUM, R_FACETS))
    assert gain[0] / gain[1] == pytest.approx(ratio, rel=2e-3)     # the second stays curved
    results = replay_curved_and_flat(tmp_path, "facets", until=400)
    assert np.max(np.abs(results["curved"] - shells)) < 1e-9


def test_facet_group_replays_and_flattens(tmp_path):
    """Recorded with a facet group, the replay is the coupled run;
    hearth-replay --flat-walls facets gives that sphere the flat form's heat
    and leaves the other as it was."""
    group = facets_file(tmp_path / "ends.facets")
    deck = facet_deck(tmp_path, f"wall_facets {group}", every=10, steps=200,
                      record="record rec 0 200")
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    coupled = shells_of(tmp_path / "shells.200.dump")
    results = replay_curved_and_flat(tmp_path, "facets")
    assert np.max(np.abs(results["curved"] - coupled)) < 1e-9
    assert np.max(np.abs(results["flat"][0] - coupled[0])) < 1e-9
    F_n = M * p.GRAVITY
    ratio = sum(conductance(F_n, p.ALUMINIUM)) / sum(conductance(F_n, p.ALUMINIUM, R_FACETS))
    gain = {k: v[1, -1] - T0 for k, v in results.items()}
    assert gain["flat"] / gain["curved"] == pytest.approx(ratio, rel=2e-3)


@pytest.mark.parametrize("name,file_args,message", [
    ("out of range", {"facets": "2 7"},
     "lists facet 7; mesh 'floor' has 4 facets (0 to 3)"),
    ("no mesh", {"mesh": "blades"},
     "keyword wall_facets: 'blades' is no mesh of a fix wall/gran defined before this fix"),
    ("bad index", {"facets": "2 x"},
     "facet indices must be integers >= 0 (0-based, in the mesh file's order), got 'x'"),
    ("twice", {"facets": "2 2"}, "facet 2 is listed twice"),
    ("bad radius", {"radius": "small"},
     "radius must be a signed radius [m] (> 0 convex, < 0 concave) or flat, got 'small'"),
    ("concave", {"radius": "-0.005"},
     "are concave with radius 0.005 m, not larger than the largest particle radius 0.01 m"),
    ("triangles", {"triangles": "5"},
     "was written for 5 triangles; mesh 'floor' has 4 (did fix mesh/surface drop degenerate"),
])
def test_facet_group_errors(tmp_path, name, file_args, message):
    group = facets_file(tmp_path / "ends.facets", **file_args)
    run = run_deck(facet_deck(tmp_path, f"wall_facets {group}"), tmp_path)
    assert run.returncode != 0
    assert message in run.output
    assert "ends.facets" in run.output or name == "no mesh"


def test_facet_groups_overlap_and_missing_file(tmp_path):
    a = facets_file(tmp_path / "a.facets", facets="1 2")
    b = facets_file(tmp_path / "b.facets", facets="2 3")
    run = run_deck(facet_deck(tmp_path, f"wall_facets {a} wall_facets {b}"), tmp_path)
    assert "facet 2 of mesh 'floor' is in two groups" in run.output
    run = run_deck(facet_deck(tmp_path, f"wall_facets {tmp_path / 'gone.facets'}"), tmp_path)
    assert "keyword 'wall_facets': cannot open" in run.output and "gone.facets" in run.output
