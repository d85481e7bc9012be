"""The fast deck's shaft: the deck's own lines drag a pressed sphere as a
smooth shaft turning at 8 rpm would, and rest while the bed settles."""
from __future__ import annotations

import math

import pytest

from cases import parameters as p
from tests.conftest import REPO, run_deck
from tests.liggghts_plugin import heat_decks as hd

R = hd.PARTICLE_RADIUS
R_SHAFT = 0.025
DECK = (REPO / "cases" / "hearth" / "in.hearth").read_text()


def deck_lines(*starts: str, containing: str = "") -> str:
    """The hearth deck's commands that begin with these words (and contain
    ``containing``), continuation lines joined."""
    text = DECK.replace("&\n", " ")
    return "\n".join(line for line in text.splitlines()
                     if any(line.startswith(s) for s in starts) and containing in line)


def shaft_deck(settle_steps: int, turn_steps: int) -> str:
    """One sphere pressed (0.1 N toward the axis) against the deck's shaft:
    settling with the resting copy, then the turning shaft, as in.hearth does."""
    return hd.header(box="-0.1 0.1 -0.1 0.1 -0.01 0.16", dt=p.TIME_STEP) + f"""
variable rotation_period index {p.ROTATION_PERIOD}
variable particle_diameter index {2 * R}
variable shaft_radius index {R_SHAFT}
variable type_blade_shaft index {p.ATOM_TYPES['blade_shaft']}
variable rolling_torsion index off
{deck_lines('variable wall_model', 'variable wall_settings', 'variable rotation_axis_z',
            'variable omega', 'variable shaft_omega', 'group turning')}
{deck_lines('fix shaft', containing="wall/gran")}
create_atoms 1 single {R_SHAFT + R - 1e-5} 0 0.05 units box
set group all diameter {2 * R} density {p.POM.density}
variable fx atom -0.1*x/sqrt(x*x+y*y)
variable fy atom -0.1*y/sqrt(x*x+y*y)
fix press all addforce v_fx v_fy 0
fix integrate all nve/sphere
variable angle equal atan2(y[1],x[1])
thermo_style custom step v_angle
thermo_modify format float %.12g
thermo {settle_steps}
run {settle_steps}
{deck_lines('unfix shaft_at_rest', 'group turning union')}
thermo {settle_steps}
run {turn_steps}
"""


def test_deck_shaft_drags_at_its_surface_speed(tmp_path):
    settle, turn = 10000, 50000
    run = run_deck(shaft_deck(settle, turn), tmp_path)
    assert run.returncode == 0, run.output
    rows = {int(r[0]): r[1] for r in run.thermo_rows()}
    assert rows[settle] == pytest.approx(0.0, abs=1e-9)         # at rest while settling
    omega = 2 * math.pi / p.ROTATION_PERIOD
    # clockwise from above; the centre (at R_s + r) moves with the contact point's
    # speed omega R_s once the sphere no longer slips
    rate = (rows[settle + turn] - rows[settle + 2 * settle]) / ((turn - 2 * settle) * p.TIME_STEP)
    assert rate == pytest.approx(-omega * R_SHAFT / (R_SHAFT + R), rel=0.01)
