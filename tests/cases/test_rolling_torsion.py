"""The deck's rolling_torsion switch: eq. A8 about the contact normal too, or not.

A sphere resting on the floor (F_n = m g) and spinning about the vertical has
no sliding at its contact point, so only the torsional part of the rolling
torque can slow it: |M| = mu_r R F_n (eq. A8, R_r = R at a wall, eq. A10), a
constant deceleration mu_r R m g / (2/5 m R^2) = 5 mu_r g / (2 R).
"""
import pytest

from cases import parameters as p
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd

R = hd.PARTICLE_RADIUS
FLOOR = p.ATOM_TYPES["floor"]
SPIN = 10.0           # rad/s about +z
SPIN_TIME = 0.1       # s


def final_spin(tmp_path, torsion: str) -> float:
    pair = p.pair_spring_dashpot(1, FLOOR)
    z0 = R - p.sphere_mass() * p.GRAVITY / pair.k_n
    work = tmp_path / torsion
    work.mkdir()
    hd.write_rectangle_stl(work / "floor.stl", -0.05, 0.05, -0.05, 0.05)
    dt = p.TIME_STEP
    deck = hd.header(dt=dt) + hd.mesh_wall("floor", "floor.stl", FLOOR, None) + hd.wall_gran(
        ["floor"], settings=f"torsionTorque {torsion}") + f"""
create_atoms 1 single 0.0 0.0 {z0:.12g} units box
set atom 1 diameter {2 * R} density {p.POM.density}
fix grav all gravity {p.GRAVITY} vector 0 0 -1
fix integrate all nve/sphere
run {round(0.2 / dt)}
set atom 1 omegaz {SPIN}
run {round(SPIN_TIME / dt)}
variable wz equal omegaz[1]
print "SPIN_AFTER ${{wz}}"
"""
    run = run_deck(deck, work)
    assert run.returncode == 0, run.output
    return float(run.output.split("SPIN_AFTER ")[1].split()[0])


def test_torsion_on_brakes_a_spinning_sphere_as_eq_A8(tmp_path):
    decel = 5 * p.SPHERE_FLOOR.rolling_friction * p.GRAVITY / (2 * R)   # 49 rad/s^2
    assert final_spin(tmp_path, "on") == pytest.approx(SPIN - decel * SPIN_TIME, rel=0.02)


def test_torsion_off_leaves_the_spin(tmp_path):
    assert final_spin(tmp_path, "off") == pytest.approx(SPIN, rel=1e-3)


def test_rolling_model_reaches_the_deck_and_stays_with_a_restart(tmp_path):
    """--rolling-model epsd2: in the record and as the deck's rolling_model
    variable (the pair style's; the walls keep cdt); a resumed case keeps its
    model (its contact histories belong to it) and says so."""
    import shutil
    import subprocess
    import sys

    from cases import casedir
    from postprocess.case import read_case
    from tests.conftest import REPO
    run = tmp_path / "case"
    shutil.copytree(REPO / "tests" / "data" / "run_beta45", run)
    spec = read_case(run)
    assert spec.rolling_model == "cdt"                        # a record from before the option
    cmd = casedir.deck_command(run, spec.replace(rolling_model="epsd2"))
    assert cmd[cmd.index("rolling_model") - 1] == "-var" and \
        cmd[cmd.index("rolling_model") + 1] == "epsd2"
    deck = (REPO / "cases" / "hearth" / "in.hearth").read_text()
    assert "rolling_friction ${rolling_model} torsionTorque" in deck
    assert 'wall_model string "model hooke/stiffness tangential history rolling_friction cdt"' \
        in deck
    out = subprocess.run([sys.executable, "-m", "cases.run", "--angle", "45", "--mode", "loss",
                          "--minutes", "1", "--resume", "--rolling-model", "epsd2",
                          "--out", str(run)], cwd=REPO, capture_output=True, text=True)
    assert out.returncode != 0
    assert "--rolling-model epsd2" in out.stderr and "runs with cdt" in out.stderr
