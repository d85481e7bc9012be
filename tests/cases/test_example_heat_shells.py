"""The example deck runs as documented and its ledger closes."""

from tests.conftest import REPO, run_deck


def test_example_deck_runs(tmp_path):
    deck = (REPO / "cases/example_heat_shells/in.example").read_text()
    run = run_deck(deck, tmp_path, variables={"cases": REPO / "cases", "out": tmp_path / "out"})
    assert run.returncode == 0, run.output[-3000:]
    rows = [r for r in run.thermo_rows() if len(r) == 9]
    step, atoms, t_full, t_gas, e_floor, e_wall, e_loss, e_stored, closure = rows[-1]
    assert atoms == 30 and step == 20000
    assert e_floor > 1.0 and e_wall > 0.0       # both walls are warmer than the bed
    assert t_full > 298.15 and t_gas > 298.15
    assert abs(closure) < 1e-6 * e_stored
    assert (tmp_path / "out" / "temperatures.dump").stat().st_size > 0
    for name in ("window.contacts", "window.start.state", "window.end.state"):
        assert (tmp_path / "out" / name).stat().st_size > 0
