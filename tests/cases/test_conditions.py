"""The conditions' temperatures of a case (cases.run --floor-temperature,
--wall-zone-temperatures, --blades-temperature, --initial-temperature,
--ambient-temperature): in the record, in the deck, checked, kept on resume."""
from __future__ import annotations

import pytest

from cases import casedir
from cases import parameters as p
from postprocess.case import read_case
from postprocess.ledger import read_ledger
from tests.conftest import REPO, run_case

SHORT = ["--angle", "45", "--mode", "adiabatic", "--minutes", "0.002", "--dump-seconds", "0.06",
         "--vtk-seconds", "1e9", "--thermo-steps", "1000", "--quiet"]


def test_the_floor_temperature_drives_the_floor_heat(tmp_path):
    """The same mechanics with the floor at 353.15 instead of 343.15 K: the
    particles start at 298.15 K and barely warm in 0.12 s, so the heat from
    the floor scales with T_floor - T_0: 55 / 45 = 1.2222 (linear model, eq. 3),
    to the particles' own warming (< 0.5 %); the other walls' heat does not
    change by that ratio."""
    heat = {}
    for T in (343.15, 353.15):
        out = tmp_path / f"floor{T:g}"
        run = run_case(*SHORT, "--floor-temperature", T, "--out", out)
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
        spec = read_case(out)
        assert spec.conditions.T_floor_K == T
        led = read_ledger(out / "ledger.txt")
        heat[T] = float(led["E_floor_J"][-1])
        assert heat[T] > 0
    assert heat[353.15] / heat[343.15] == pytest.approx(55.0 / 45.0, rel=5e-3)


def test_temperatures_reach_the_deck_and_are_checked(tmp_path):
    import shutil
    case = tmp_path / "case"                  # deck_command copies the deck into its case
    shutil.copytree(REPO / "tests" / "data" / "run_beta45", case)
    spec = read_case(case)
    c = spec.conditions
    hot = spec.replace(conditions=type(c)(**{**c.__dict__, "T_floor_K": 353.15,
                                             "T_wall_zones_K": [340.0, 330.0, 320.0, 310.0],
                                             "T_ambient_K": 293.15}))
    cmd = casedir.deck_command(case, hot)
    pairs = {cmd[k + 1]: cmd[k + 2] for k in range(len(cmd) - 2) if cmd[k] == "-var"}
    assert pairs["T_floor"] == "353.15" and pairs["T_ambient"] == "293.15"
    assert [pairs[f"T_zone{k}"] for k in range(1, 5)] == ["340.0", "330.0", "320.0", "310.0"]
    assert "T_blades" not in pairs and "T_initial" not in pairs   # the defaults: conditions.in's
    assert "T_floor" not in casedir.deck_command(case, spec)
    bad = run_case(*SHORT, "--floor-temperature", "-5", "--out", tmp_path / "bad")
    assert bad.returncode != 0 and "--floor-temperature must be in (0, 2000) K, got -5" in bad.stderr
    assert not (tmp_path / "bad").exists()
    zones = run_case(*SHORT, "--wall-zone-temperatures", "300", "310", "--out", tmp_path / "z")
    assert zones.returncode != 0 and "--wall-zone-temperatures" in zones.stderr


def test_a_resumed_case_keeps_its_temperatures(tmp_path):
    import shutil
    run = tmp_path / "case"
    shutil.copytree(REPO / "tests" / "data" / "run_beta45", run)
    out = run_case("--angle", "45", "--mode", "loss", "--minutes", "1", "--resume",
                   "--blades-temperature", "320", "--out", run)
    assert out.returncode != 0
    assert "--blades-temperature: a resumed run keeps the temperatures of its record" in out.stderr
    assert p.BLADE_SHAFT_TEMPERATURE == read_case(run).conditions.T_blades_shaft_K
