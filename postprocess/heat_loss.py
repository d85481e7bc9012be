"""Heat-loss parameters from eq. 13 of the paper.

Eq. 13 as printed, alpha*A_i = alpha*A_0 - [1 - 10 (T_0 - T_i)/T_0] * RFSA_i,
lacks a dimensional coefficient (conventions 3): with RFSA in % and T in
deg C it gives -9 W/K at 90 deg.  Fitting one coefficient k to Table 2 by
least squares, alpha*A_i = alpha*A_0 - k [1 - 10 (T_0 - T_i)/T_0] RFSA_i,
over 15-90 deg gives k = 0.1007 W/(K %); the round value k = 0.1 W/(K %)
(10 W/K per unit RFSA fraction) reproduces every entry of Table 2 within
0.022 W/K (tests/postprocess/test_heat_loss.py).  The reference angle itself
(0 deg) takes alpha*A_0 as measured: applying eq. 13 there too would subtract
k * RFSA_0 = 0.25 W/K, and Table 2 lists 4.04 W/K, so the paper does not.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

# read_table and TableFormatError moved to tables.py; still importable from here
from postprocess.tables import TableFormatError, read_table

DATA = Path(__file__).with_name("data")
TABLE_A2 = DATA / "paper_table_A2.csv"
TABLE_2 = DATA / "paper_table_2.csv"
#: k of eq. 13 [W/(K %)], see the module docstring.
HEAT_LOSS_COEFFICIENT = 0.1
KELVIN = 273.15


def _reference_alpha_A() -> float:
    """alpha*A_0 of the 0 deg experiments (section 4.1), the 0 deg row of Table 2 [W/K]."""
    t = read_table(TABLE_2, ["angle_deg", "alpha_A_W_per_K"])
    return float(t["alpha_A_W_per_K"][t["angle_deg"] == 0][0])


#: alpha*A_0 [W/K], read once from data/paper_table_2.csv.
ALPHA_A_0 = _reference_alpha_A()


def bracket(T_i_K, T_0_K):
    """[1 - 10 (T_0 - T_i)/T_0] with T_0 in deg C (as the paper states)."""
    T_0_C = T_0_K - KELVIN
    return 1.0 - 10.0 * (T_0_K - np.asarray(T_i_K)) / T_0_C


def heat_loss_parameter(rfsa_percent, T_i_K, T_0_K, alpha_A_0: float = ALPHA_A_0,
                        coefficient: float = HEAT_LOSS_COEFFICIENT):
    """Eq. 13 with its coefficient: alpha*A_i [W/K]."""
    return alpha_A_0 - coefficient * bracket(T_i_K, T_0_K) * np.asarray(rfsa_percent)


def fitted_coefficient(rfsa_percent, T_i_K, T_0_K, alpha_A_i, alpha_A_0: float = ALPHA_A_0) -> float:
    """Least-squares k of eq. 13 for a set of alpha*A_i [W/(K %)]."""
    x = bracket(T_i_K, T_0_K) * np.asarray(rfsa_percent)
    y = alpha_A_0 - np.asarray(alpha_A_i)
    return float(np.dot(x, y) / np.dot(x, x))


def heat_loss_table(table_a2: str | Path = TABLE_A2) -> tuple[np.ndarray, np.ndarray]:
    """(angles, alpha*A) from a Table A2-like file (RFSA, quasi-adiabatic T)."""
    t = read_table(table_a2, ["angle_deg", "rfsa_percent", "final_temperature_adiabatic_K"])
    zero = np.flatnonzero(t["angle_deg"] == 0)
    if len(zero) != 1:
        raise TableFormatError(f"{table_a2}: needs exactly one row at angle_deg 0 (T_0)")
    T_0 = t["final_temperature_adiabatic_K"][zero[0]]
    alpha = heat_loss_parameter(t["rfsa_percent"], t["final_temperature_adiabatic_K"], T_0)
    alpha[zero[0]] = ALPHA_A_0          # the reference: measured, not from eq. 13
    return t["angle_deg"], alpha


def print_heat_loss_table(table_a2: str | Path = TABLE_A2) -> None:
    """heat_loss_table printed as CSV: angle_deg,alpha_A_W_per_K."""
    angles, alpha = heat_loss_table(table_a2)
    print("angle_deg,alpha_A_W_per_K")
    for ang, v in zip(angles, alpha):
        print(f"{ang:g},{v:.3f}")
