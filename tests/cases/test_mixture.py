"""Particle mixtures (cases/mixture.py): the split of a bed into types, each
pair's spring-dashpot from its own masses, and a small mixed bed on the real
deck whose per-type outputs and stored heat are checked by hand."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cases import mixture
from cases import parameters as p
from cases.materials import LIBRARY
from postprocess.case import read_case
from postprocess.dumps import read_dump
from postprocess.ledger import energy_balance, read_ledger
from postprocess.runfiles import dump_files
from postprocess.tables import read_table
from postprocess.temperatures import (
    distributions_figure,
    load_run,
    type_temperatures,
    volume_mean_temperature,
)
from tests.conftest import run_case


def test_a_bed_is_split_by_the_largest_remainder():
    assert mixture.counts_of([0.6, 0.4], 5) == [3, 2]
    assert mixture.counts_of([1 / 3, 1 / 3, 1 / 3], 10) == [4, 3, 3]     # tie: the earlier type
    assert mixture.counts_of([0.55, 0.45], 606) == [333, 273]             # 333.3 / 272.7
    types = mixture.particle_types(["POM:0.02:0.7", "glass:0.01:0.3"], 10)
    assert [(t.atom_type, t.material, t.diameter_m, t.count) for t in types] == \
        [(1, "POM", 0.02, 7), (5, "glass", 0.01, 3)]
    drawn = mixture.draw_types(types, seed=4)
    assert sorted(drawn.tolist()) == [1] * 7 + [5] * 3
    assert not np.array_equal(drawn, mixture.draw_types(types, seed=5))


@pytest.mark.parametrize("texts,total,message", [
    (["POM:0.02"], 10, "takes MATERIAL:DIAMETER:SHARE[:T0] (e.g. POM:0.02:0.7), got 'POM:0.02'"),
    (["glas:0.02:1"], 10, "no material 'glas' in the library (did you mean 'glass'?"),
    (["POM:0.2:1"], 10, "diameter must be in [0.002, 0.1] m, got 0.2"),
    (["POM:0.02:0"], 10, "share must be in (0, 1], got 0"),
    (["POM:0.02:0.5", "glass:0.01:0.4"], 10, "the shares must sum to 1, got 0.5 + 0.4 = 0.9"),
    (["POM:0.02:0.99", "glass:0.01:0.01"], 10, "--particle-type glass:0.01:0.01: no particle"),
])
def test_bad_particle_types_name_what_is_wrong(texts, total, message):
    with pytest.raises(mixture.MixtureError) as err:
        mixture.particle_types(texts, total)
    assert message in str(err.value)


def test_each_pair_takes_its_own_masses():
    """k_n = m_eff (pi^2 + ln^2 e) / t_n^2 (eq. A3) with m_eff of the pair
    (eq. A4): POM 20 mm with alumina 14 mm, alumina with the floor (a wall:
    m_eff = m); the paper's single POM type gives the deck's own include."""
    types = mixture.particle_types(["POM:0.02:0.5", "alumina:0.014:0.5"], 4)
    ms = mixture.material_set(types)
    m_pom = 1420.0 * math.pi / 6 * 0.02 ** 3
    m_al = 3970.0 * math.pi / 6 * 0.014 ** 3
    t_n, e_pp, e_pw = 6e-4, 0.85, 0.75
    assert ms.spring(1, 5).k_n == pytest.approx(
        m_pom * m_al / (m_pom + m_al) * (math.pi ** 2 + math.log(e_pp) ** 2) / t_n ** 2, rel=1e-12)
    assert ms.spring(5, 2).k_n == pytest.approx(
        m_al * (math.pi ** 2 + math.log(e_pw) ** 2) / t_n ** 2, rel=1e-12)
    assert ms.contact(5, 4).sliding_friction == p.SPHERE_BLADE_SHAFT.sliding_friction
    assert ms.materials[4] == LIBRARY["alumina"].material
    single = mixture.materials_include(mixture.particle_types(["POM:0.02:1"], 606))
    commands = [line for line in p.materials_include().splitlines() if line.startswith("fix")]
    assert [line for line in single.splitlines() if line.startswith("fix")] == commands


def test_a_mixed_bed_on_the_deck_by_hand(tmp_path, capsys):
    """Five spheres, 3 POM of 20 mm and 2 alumina of 14 mm, on a floor at
    423.15 K for 0.6 s: the dump has each type's count and radius, the
    per-type statistics are the dump's, and the heat the ledger stores is
    sum rho_t V_t c_t (volume mean - T_0) with each type's own material (to
    0.5 %; POM's properties for the alumina would miss by more than 5 %)."""
    out = tmp_path / "mixed"
    run = run_case("--angle", "45", "--mode", "adiabatic", "--minutes", "0.01",
                   "--dump-seconds", "0.3", "--vtk-seconds", "1e9", "--thermo-steps", "1000",
                   "--quiet", "--particles", "5", "--floor-temperature", "423.15",
                   "--particle-type", "POM:0.02:0.6", "--particle-type", "alumina:0.014:0.4",
                   "--out", out)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    spec = read_case(out)
    assert [(t.atom_type, t.count) for t in spec.bed.types] == [(1, 3), (5, 2)]
    frame = read_dump(dump_files(out)[-1])[0]
    kind = frame["type"].astype(int)
    assert sorted(kind.tolist()) == [1, 1, 1, 5, 5]
    assert set(frame["radius"][kind == 1]) == {0.01} and set(frame["radius"][kind == 5]) == {0.007}
    T0 = spec.conditions.T_initial_K
    rho_c = {t: LIBRARY[m].material.density * LIBRARY[m].material.heat_capacity
             for t, m in ((1, "POM"), (5, "alumina"))}
    vm = volume_mean_temperature(frame)
    by_hand = sum(rho_c[k] * math.pi / 6 * (2 * r) ** 3 * (v - T0)
                  for k, r, v in zip(kind, frame["radius"], vm, strict=True))
    stored = energy_balance(read_ledger(out / "ledger.txt"))["E_stored_J"]
    assert by_hand > 1.0 and by_hand == pytest.approx(stored, rel=5e-3)
    wrong = by_hand + sum((rho_c[1] - rho_c[5]) * math.pi / 6 * (2 * r) ** 3 * (v - T0)
                          for k, r, v in zip(kind, frame["radius"], vm, strict=True) if k == 5)
    assert abs(wrong / stored - 1) > 0.05
    # the report's per-type statistics are the dump's own
    frames, _ = load_run(out)
    lines = type_temperatures(out, frames, spec)
    for t in (1, 5):
        rows = read_table(out / f"temperatures_type{t}.csv",
                          ["t_min", "mean_surface_temperature_K"])
        assert rows["mean_surface_temperature_K"][-1] == pytest.approx(
            frame["f_Temp"][kind == t].mean(), abs=1e-9)
    assert lines[1].startswith("type 5 (2 alumina, 14 mm): mean surface temperature")
    assert lines[1].endswith("0.0 % off the floor (temperatures_type5.csv)")
    # the distributions: the bed's and each type's, with each one's sigma
    capsys.readouterr()
    distributions_figure([out], [0.01], 0.25, out=tmp_path / "d.png")
    printed = capsys.readouterr().out
    for t, label in ((1, "type 1 (POM, 20 mm)"), (5, "type 5 (alumina, 14 mm)")):
        assert f"mixed, {label}: t = 0.01 min, sigma = {frame['f_Temp'][kind == t].std():.3f} K" \
            in printed


def _bed(out, minutes, resume=False):
    bed = ["--resume"] if resume else [
        "--particles", "5", "--floor-temperature", "423.15", "--particle-type", "POM:0.02:0.6",
        "--particle-type", "alumina:0.014:0.4:350"]
    return run_case("--angle", "45", "--mode", "adiabatic", "--minutes", minutes,
                    "--dump-seconds", "0.15", "--vtk-seconds", "1e9", "--restart-seconds", "0.3",
                    "--thermo-steps", "1000", "--quiet", *bed, "--out", out)


def test_a_type_starts_at_its_own_temperature_and_a_restart_keeps_it(tmp_path):
    """alumina:0.014:0.4:350 (fix heat/shells type_temperature): at t = 0 the
    alumina's every shell is at 350 K, the POM's at 298.15 K; the ledger
    books only what happens from then on (stored = sum m c (volume mean -
    own start), by hand to 0.5 %); resumed from its restart half way, the
    run ends exactly as the one run straight through (the restart does not
    start the types again)."""
    straight = tmp_path / "straight"
    assert _bed(straight, "0.01").returncode == 0
    spec = read_case(straight)
    assert [t.initial_temperature_K for t in spec.bed.types] == [None, 350.0]
    first = read_dump(dump_files(straight)[0])[0].sorted_by_id()
    kind = first["type"].astype(int)
    shells = np.array([first[c] for c in first.columns if c.startswith("f_heat_shells[")]).T
    assert np.all(shells[kind == 5] == 350.0) and np.all(shells[kind == 1] == 298.15)
    last = read_dump(dump_files(straight)[-1])[0].sorted_by_id()
    start = np.where(kind == 5, 350.0, 298.15)
    rho_c = np.where(kind == 5, 3970.0 * 765.0, 1420.0 * 1460.0)
    by_hand = float(np.sum(rho_c * math.pi / 6 * (2 * last["radius"]) ** 3
                           * (volume_mean_temperature(last) - start)))
    balance = energy_balance(read_ledger(straight / "ledger.txt"))
    assert abs(by_hand) > 0.5 and balance["E_stored_J"] == pytest.approx(by_hand, rel=5e-3)
    assert abs(balance["closure_relative"]) < 1e-8
    resumed = tmp_path / "resumed"
    assert _bed(resumed, "0.005").returncode == 0
    run = _bed(resumed, "0.01", resume=True)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert (resumed / "dump" / dump_files(straight)[-1].name).read_bytes() == \
        dump_files(straight)[-1].read_bytes()


def test_a_types_temperature_is_checked():
    with pytest.raises(mixture.MixtureError, match=r"T0 must be in \(0, 2000\) K, got 'hot'"):
        mixture.particle_types(["POM:0.02:1:hot"], 5)
    types = mixture.particle_types(["POM:0.02:0.6", "glass:0.01:0.4:320"], 5)
    assert mixture.heat_keywords(types) == ["type_temperature 5 320"]
