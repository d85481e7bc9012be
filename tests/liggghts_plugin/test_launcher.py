"""The launcher runs decks like the stock `liggghts` binary, plus our styles."""
import pytest

# Two free spheres; `check/natoms` is a project style (liggghts_plugin/src).
DECK = """
atom_style granular
atom_modify map array sort 0 0
communicate single vel yes
boundary f f f
newton off
units si
region box block -0.1 0.1 -0.1 0.1 0 0.1 units box
create_box 1 box
create_atoms 1 single -0.05 0 0.05 units box
create_atoms 1 single 0.05 0 0.05 units box
set group all diameter 0.02 density 1420
fix chk all check/natoms 10 expect ${nexpect}
thermo_style custom step atoms f_chk
thermo 10
run 20
"""


@pytest.mark.parametrize("nprocs", [1, 2])
def test_project_style_runs(deck_runner, nprocs):
    run = deck_runner(DECK, nprocs=nprocs, variables={"nexpect": 2})
    assert run.returncode == 0, run.output
    rows = run.thermo_rows()
    assert [r[0] for r in rows] == [0, 10, 20]
    assert all(r[1] == 2 and r[2] == 2 for r in rows)
    assert (run.workdir / "log.liggghts").exists()


def test_project_style_reports_mismatch(deck_runner):
    run = deck_runner(DECK, variables={"nexpect": 3})
    assert run.returncode != 0
    assert "check/natoms" in run.output
    assert "holds 2 atoms, expected 3" in run.output


def test_unknown_style_fails_with_liggghts_error(deck_runner):
    run = deck_runner(DECK.replace("check/natoms 10 expect ${nexpect}",
                                   "no/such/style 10"))
    assert run.returncode != 0
    assert "Invalid fix style" in run.output


def test_bad_keyword_names_it(deck_runner):
    run = deck_runner(DECK.replace("expect ${nexpect}", "expekt 2"))
    assert run.returncode != 0
    assert "unknown keyword 'expekt'" in run.output
