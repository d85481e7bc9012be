"""Case files (cases/casefile.py): cases/paper.toml is today's defaults, key
by key; bad files are refused with their section, key and value."""
from __future__ import annotations

import numpy as np
import pytest

from cases import parameters as p
from cases import run
from cases.casefile import CaseFileError, case_arguments
from tests.conftest import REPO, run_case

PAPER = REPO / "cases" / "paper.toml"


def record(argv: list[str]) -> dict:
    args = run.parser().parse_args(run.expand_case_file(argv))
    spec, options, _ = run.case_from_args(args)
    return {"spec": spec.to_dict(), "ranks": options.ranks, "replay": options.replay}


def test_the_paper_file_is_todays_defaults(tmp_path):
    """The demo's case from the file and from the options alone: the same
    record, field by field (geometry, bed and placement, conditions,
    mechanics, thermal model, run and replay settings)."""
    out = ["--out", str(tmp_path / "beta45_loss")]
    plain = record(["--angle", "45", "--mode", "loss", "--minutes", "100", "--mpi", "2",
                    "--replay", "--dump-seconds", "60", "--vtk-seconds", "3.75", *out])
    from_file = record(["--case", str(PAPER), "--mpi", "2", "--vtk-seconds", "3.75", *out])
    assert from_file == plain
    # the options after --case override the file
    other = record(["--case", str(PAPER), "--angle", "90", "--floor-temperature", "350", *out])
    assert other["spec"]["angle_deg"] == 90.0
    assert other["spec"]["conditions"]["T_floor_K"] == 350.0


def test_the_calibrated_mechanics_is_table_a1_with_its_one_change(tmp_path):
    """--mechanics calibrated (or [mechanics] variant) records the variant and
    its change; --contact changes apply on top, the later winning."""
    from cases import parameters as p
    out = ["--out", str(tmp_path / "beta45_adiabatic_calibrated")]
    spec = record(["--angle", "45", "--mode", "adiabatic", "--mechanics", "calibrated", *out])["spec"]
    change = f"sphere_sphere.sliding_friction={p.CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION:g}"
    assert spec["mechanics"] == "calibrated" and spec["contact_overrides"] == [change]
    pairs = p.pair_contacts(spec["contact_overrides"])
    assert pairs[(1, 1)].sliding_friction == p.CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION != 0.3
    assert [pairs[k] for k in ((1, 2), (1, 3), (1, 4))] == [p.PAIR_CONTACT[k] for k in
                                                             ((1, 2), (1, 3), (1, 4))]
    toml = tmp_path / "calibrated.toml"
    toml.write_text(PAPER.read_text().replace('variant = "paper"', 'variant = "calibrated"'))
    from_file = record(["--case", str(toml), "--contact", "sphere_sphere.sliding_friction=0.35",
                        *out])["spec"]
    assert from_file["contact_overrides"] == [change, "sphere_sphere.sliding_friction=0.35"]
    assert p.pair_contacts(from_file["contact_overrides"])[(1, 1)].sliding_friction == 0.35
    paper = record(["--angle", "45", *out])["spec"]
    assert paper["mechanics"] == "paper" and "contact_overrides" not in paper


@pytest.mark.parametrize("text,message", [
    ("[rigg]\nblade_angle = 45.0\n", "unknown section [rigg] (did you mean 'rig'?)"),
    ("[rig]\nblade_angle = 45.0\nblade_hight = 0.1\n",
     "[rig] unknown key 'blade_hight' (did you mean 'blade_height'?)"),
    ("[rig]\nblade_angle = \"steep\"\n", "[rig] blade_angle must be a number, got 'steep'"),
    ("[rig]\nblade_angle = 45.0\n[particles]\ncount = 606.5\n",
     "[particles] count must be int, got 606.5"),
    ("[rig]\nblade_angle = 45.0\n[walls]\nwall_zone_temperatures = 330.0\n",
     "[walls] wall_zone_temperatures must be a list, got 330.0"),
    ("[rig]\nblade_angle = 45.0\n[particles]\nmaterial = \"glass\"\n",
     "[particles] material = 'glass' needs its diameter (m)"),
    ("[rig]\nblade_angle = 45.0\n[particles]\ndiameter = 0.02\n[[particles.types]]\n"
     "material = \"POM\"\ndiameter = 0.02\nshare = 1.0\n",
     "[particles] diameter and [[particles.types]]: give each type's diameter in its entry"),
    ("[rig]\nblade_angle = 45.0\n[[particles.types]]\nmaterial = \"POM\"\ndiameter = 0.02\n",
     "[[particles.types]] 1: needs share (of material [-], diameter [m], share [-])"),
    ("[rig]\nblade_angle = 45.0\n[[particles.types]]\nmaterial = \"POM\"\ndiametre = 0.02\n",
     "[[particles.types]] 1: unknown key 'diametre' (did you mean 'diameter'?"),
    ("[rig]\nblade_angle = 45.0\n[[particles.types]]\nmaterial = \"POM\"\ndiameter = \"2 cm\"\n"
     "share = 1.0\n", "[[particles.types]] 1 diameter must be a number, got '2 cm'"),
    ("[particles]\ncount = 606\n", "[rig] blade_angle is required"),
    ("[rig\nblade_angle = 45.0\n", "not TOML"),
])
def test_bad_case_files_name_section_key_and_value(tmp_path, text, message):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(CaseFileError) as err:
        case_arguments(f)
    assert message in str(err.value) and str(f) in str(err.value)


def test_a_probe_outside_the_floor_is_refused_before_anything_is_written(tmp_path):
    f = tmp_path / "probes.toml"
    f.write_text(PAPER.read_text() + '\n[[probes]]\nname = "TC9"\nkind = "volume"\nx = 0.2\n'
                 'y = 0.2\nz = 0.01\nradius = 0.02\n')
    out = tmp_path / "case"
    res = run_case("--case", f, "--out", out, timeout=60)
    assert res.returncode != 0 and not out.exists()
    assert "probe 'TC9': (x, y) = (0.2, 0.2) m lies outside the floor (radius 0.275 m)" in res.stderr


def test_values_out_of_range_are_refused_before_anything_is_written(tmp_path):
    """A value the file reads but cases.run refuses (a blade that does not
    fit the floor): the same message as the option's, nothing written."""
    f = tmp_path / "floor.toml"
    f.write_text(PAPER.read_text().replace("floor_diameter = 0.550", "floor_diameter = 0.100"))
    out = tmp_path / "case"
    res = run_case("--case", f, "--out", out, timeout=60)
    assert res.returncode != 0 and "the outer blade cuts the outer wall" in res.stderr
    assert not out.exists()
    missing = run_case("--case", tmp_path / "nowhere.toml", "--out", out)
    assert missing.returncode != 0 and "nowhere.toml" in missing.stderr


def test_the_industrial_floor_runs_end_to_end(tmp_path):
    """cases/examples/industrial_floor.toml, not the paper's floor: 1 m, two
    arms of six blades, 1500 alumina pellets of two sizes, a graded wall; two
    revolutions of a faster arm (40 rpm) as a smoke run."""
    from postprocess.case import read_case
    from postprocess.dumps import read_dump
    from postprocess.ledger import energy_balance, read_ledger
    from postprocess.runfiles import dump_files
    from postprocess.temperatures import load_run, type_temperatures
    example = REPO / "cases" / "examples" / "industrial_floor.toml"
    out = tmp_path / "industrial"
    res = run_case("--case", example, "--rpm", "40", "--minutes", "0.05", "--settle-time", "0.05",
                   "--dump-seconds", "0.75", "--vtk-seconds", "1e9", "--restart-seconds", "1e9",
                   "--quiet", "--out", out)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    spec = read_case(out)
    assert spec.geometry["arm_count"] == 2 and spec.geometry["floor_diameter"] == 1.0
    assert [(t.material, t.diameter_m, t.count) for t in spec.bed.types] == \
        [("alumina", 0.02, 900), ("alumina", 0.012, 600)]
    assert spec.conditions.T_wall_zones_K == [413.15, 393.15, 373.15, 353.15]
    frame = read_dump(dump_files(out)[-1])[0]
    assert frame.timestep == spec.total_steps and len(frame["id"]) == 1500
    for t in spec.bed.types:
        assert (frame["type"] == t.atom_type).sum() == t.count
    T = frame["f_Temp"]
    assert T.min() >= 298.15 - 1e-6 and T.max() > 299.0      # the floor at 423 K heats them
    assert energy_balance(read_ledger(out / "ledger.txt"))["closure_relative"] < 1e-6
    frames, _ = load_run(out)
    assert len(type_temperatures(out, frames, spec)) == 2
    # the file's probes are the run's: compare finds them without --probes
    from postprocess.compare import compare
    from postprocess.probes import RUN_PROBES, read_probes, volume_series
    from postprocess.tables import read_table
    assert read_probes(out / RUN_PROBES) == read_probes(example)
    t, series = volume_series(out, [p for p in read_probes(example) if p.name == "TC1"])
    assert np.isfinite(series["TC1"][-1])
    measured = tmp_path / "measured.csv"
    measured.write_text(f"t_min,TC1_K\n{t[-1]:.6f},300.0\n")
    metrics = read_table(compare([out], measured, None, out=tmp_path / "compare"),
                         ["bias_K"])
    assert metrics["bias_K"][0] == pytest.approx(series["TC1"][-1] - 300.0, abs=1e-5)


def test_alpha_A_by_eq_13_from_the_rigs_own_numbers(tmp_path):
    """[heat] alpha_A_eq13 = [alpha*A_0, RFSA, T_i, T_0]: at the paper's 45 deg
    (Table A2: 16.8 %, 341.85 K; T_0 343.15 K, alpha*A_0 4.04 W/K) by hand
    4.04 - 0.1 (1 - 10 * 1.3 / 70) 16.8 = 2.6720 W/K, Table 2's 2.66 within
    its 0.022 W/K; an eq. 13 below zero is refused."""
    f = tmp_path / "eq13.toml"
    f.write_text(PAPER.read_text().replace(
        'mode = "loss"', 'mode = "loss"\nalpha_A_eq13 = [4.04, 16.8, 341.85, 343.15]'))
    spec = record(["--case", str(f), "--out", str(tmp_path / "c")])["spec"]
    assert spec["alpha_A_W_per_K"] == pytest.approx(4.04 - 0.1 * (1 - 10 * 1.3 / 70) * 16.8,
                                                    rel=1e-9)
    assert abs(spec["alpha_A_W_per_K"] - 2.66) < 0.022
    with pytest.raises(run.CaseError, match=r"eq. 13 gives alpha\*A = -.* W/K < 0"):
        record(["--angle", "45", "--alpha-A-eq13", "1.0", "90", "343", "343.15",
                "--out", str(tmp_path / "d")])
    with pytest.raises(run.CaseError, match="RFSA must be in"):
        record(["--angle", "45", "--alpha-A-eq13", "4.04", "120", "341", "343.15",
                "--out", str(tmp_path / "e")])


def test_a_wall_of_another_material(tmp_path):
    """[walls] floor_material = "alumina": the record names it, materials.in
    gives the floor type (2) alumina's E, nu, lambda and c_p and keeps the
    particles' and the other walls'; a part or a material that does not
    exist is refused with the accepted ones."""
    from cases import parameters as p
    from cases.materials import LIBRARY
    f = tmp_path / "floor.toml"
    f.write_text(PAPER.read_text().replace("[walls]", '[walls]\nfloor_material = "alumina"'))
    out = tmp_path / "alumina_floor"
    res = run_case("--case", f, "--mode", "adiabatic", "--minutes", "0.001",
                   "--dump-seconds", "0.03", "--vtk-seconds", "1e9", "--restart-seconds", "1e9",
                   "--settle-time", "0.01", "--quiet", "--out", out)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    from postprocess.case import read_case
    assert read_case(out).wall_materials == {"floor": "alumina"}
    text = (out / "materials.in").read_text()
    al = LIBRARY["alumina"].material

    def column(name):
        line = [ln for ln in text.splitlines() if f" {name} peratomtype " in ln][0]
        return [float(v) for v in line.split()[-4:]]
    assert column("youngsModulus") == [p.POM.youngs_modulus, al.youngs_modulus,
                                       p.STEEL.youngs_modulus, p.STEEL.youngs_modulus]
    assert column("thermalConductivity") == [p.POM.thermal_conductivity, al.thermal_conductivity,
                                             p.STEEL.thermal_conductivity, p.STEEL.thermal_conductivity]
    assert column("thermalCapacity")[1] == al.heat_capacity
    for bad, message in (("ceiling=steel", "PART one of floor, outer_wall, blade_shaft"),
                         ("floor=alumnia", "no material 'alumnia' in the library")):
        with pytest.raises(run.CaseError, match=message):
            record(["--angle", "45", "--wall-material", bad, "--out", str(tmp_path / "y")])


def test_the_sub_cycling_interval_is_the_models_own_unless_given(tmp_path):
    """--every: parameters.THERMAL_EVERY for the radial model,
    THERMAL_EVERY_CELLS with --cells, the given one otherwise; a resumed case
    keeps its record's and refuses another."""
    base = ["--angle", "45", "--mode", "loss", "--minutes", "1", "--out", str(tmp_path / "x")]
    assert record(base)["spec"]["every"] == p.THERMAL_EVERY == 100
    assert record(base + ["--cells", "48"])["spec"]["every"] == p.THERMAL_EVERY_CELLS == 500
    assert record(base + ["--cells", "48", "--every", "100"])["spec"]["every"] == 100
    assert record(base + ["--every", "50"])["spec"]["every"] == 50
    with pytest.raises(run.CaseError, match=r"--every must be an integer in \[1, 1000000\] "
                                            r"time steps, got 0"):
        record(base + ["--cells", "48", "--every", "0"])
    from postprocess.case import read_case, write_case
    from tests.postprocess.test_case import REFERENCE_STATE
    started = tmp_path / "started"
    started.mkdir()
    write_case(started, read_case(REFERENCE_STATE / "beta45_member0").replace(cells=48, every=500))
    resumed = ["--angle", "45", "--mode", "loss", "--minutes", "1", "--resume", "--out", str(started)]
    assert record(resumed)["spec"]["every"] == 500 == record(resumed + ["--every", "500"])["spec"]["every"]
    with pytest.raises(run.CaseError, match=r"--every 100: .* runs with every 500 steps .*a "
                                            r"resumed run keeps its sub-cycling"):
        record(resumed + ["--every", "100"])
