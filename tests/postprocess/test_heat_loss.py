"""Eq. 13 with its coefficient reproduces Table 2 from Table A2."""
import numpy as np
import pytest

from postprocess import heat_loss as hl


def test_table_2_reproduced():
    angles, alpha = hl.heat_loss_table()
    t2 = hl.read_table(hl.TABLE_2, ["angle_deg", "alpha_A_W_per_K"])
    assert np.array_equal(angles, t2["angle_deg"])
    assert np.max(np.abs(alpha - t2["alpha_A_W_per_K"])) < 0.03


def test_fitted_coefficient():
    a2 = hl.read_table(hl.TABLE_A2, ["angle_deg", "rfsa_percent", "final_temperature_adiabatic_K"])
    t2 = hl.read_table(hl.TABLE_2, ["angle_deg", "alpha_A_W_per_K"])
    k = hl.fitted_coefficient(a2["rfsa_percent"][1:], a2["final_temperature_adiabatic_K"][1:],
                              a2["final_temperature_adiabatic_K"][0], t2["alpha_A_W_per_K"][1:])
    assert k == pytest.approx(0.1007, abs=5e-4)
    assert k == pytest.approx(hl.HEAT_LOSS_COEFFICIENT, rel=0.01)


def test_hand_computed_45_degrees():
    # T_0 = 70.00 C, T_45 = 68.70 C: bracket = 1 - 10*1.30/70 = 0.814286;
    # 4.04 - 0.1 * 0.814286 * 16.8 = 2.672 W/K
    assert hl.heat_loss_parameter(16.8, 341.85, 343.15) == pytest.approx(2.6720, abs=1e-4)


def test_printed_form_alone_fails():
    """Without the coefficient eq. 13 gives nonsense (conventions 3)."""
    assert hl.heat_loss_parameter(30.5, 341.31, 343.15, coefficient=1.0) < 0


def test_cli_prints_csv():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-m", "postprocess", "heat-loss"], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    assert out[0] == "angle_deg,alpha_A_W_per_K"
    assert out[1] == "0,4.040" and out[4] == "45,2.672"


def test_bad_table_named(tmp_path):
    import subprocess
    import sys
    bad = tmp_path / "t.csv"
    bad.write_text("angle,rfsa\n0,2.5\n")
    proc = subprocess.run([sys.executable, "-m", "postprocess", "heat-loss", "--table", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 1
    assert str(bad) in proc.stderr and "missing column(s) angle_deg" in proc.stderr
