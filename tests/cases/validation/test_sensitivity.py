"""The sensitivity campaign's bookkeeping (cases/validation/sensitivity.py):
its points, the changes they make, the stays on and off the floor, the table."""
from __future__ import annotations

import numpy as np
import pytest

from cases import parameters as p
from cases.casedir import CaseError
from cases.validation import sensitivity as s


def test_points_and_their_changes():
    ids = s.point_ids((45,))
    calibrated = [f"beta{a}_mechanics_{v}" for v in ("calibrated", "paper")
                  for a in (0, 15, 30, 45, 60, 75, 90)]
    assert ids[0] == "beta45_control" and ids[-14:] == calibrated
    assert len(ids) == 1 + sum(len(i.values) for i in s.INPUTS) + 14
    assert len(set(ids)) == len(ids)
    angle, i, v = s.parse_id("beta15_mechanics_calibrated")     # run from t = 0
    assert angle == 15 and i.option == "--mechanics" and not s.restartable(i, v)
    angle, i, v = s.parse_id("beta45_sliding_sphere_walls_0.5")
    assert angle == 45 and i.name == "sliding_sphere_walls" and v == 0.5
    assert s.contact_overrides(i, v) == ["sphere_floor.sliding_friction=0.5",
                                         "sphere_outer_wall.sliding_friction=0.5",
                                         "sphere_blade_shaft.sliding_friction=0.5"]
    _, i, v = s.parse_id("beta90_rolling_all_x2")                # a factor on Table A1
    assert s.contact_overrides(i, v) == ["sphere_sphere.rolling_friction=0.03",
                                         "sphere_floor.rolling_friction=0.04",
                                         "sphere_outer_wall.rolling_friction=0.04",
                                         "sphere_blade_shaft.rolling_friction=0.04"]
    assert s.restartable(i, v)
    # a shorter collision time shortens the time step, the rig is built at t = 0
    assert not s.restartable(*s.parse_id("beta45_collision_time_all_x0.5")[1:])
    assert s.restartable(*s.parse_id("beta45_collision_time_all_x2")[1:])
    assert not s.restartable(*s.parse_id("beta60_blade_height_0.1")[1:])
    assert not s.restartable(*s.parse_id("beta45_rolling_model_epsd2")[1:])
    assert s.restartable(None, None)
    for i in s.INPUTS:                     # every change is one cases.run accepts
        for v in i.values:
            if i.contact:
                p.pair_contacts(s.contact_overrides(i, v))
    with pytest.raises(CaseError, match="no sensitivity point 'beta45_friction_0.5'"):
        s.parse_id("beta45_friction_0.5")


def test_stays_count_completed_runs_only():
    # 3 particles x 8 dumps; True = off the floor
    off = np.array([[0, 1, 1, 1, 0, 0, 1, 0],
                    [1, 1, 0, 0, 0, 0, 0, 1],
                    [0, 0, 0, 0, 0, 0, 0, 0]], dtype=bool).T
    off_runs, on_runs = s.stays(off)
    # particle 0: off 3 (dumps 1-3), on 2 (4-5), off 1 (6); the first and
    # last runs touch the window's ends; particle 1: on 5 (2-6); particle 2 none
    assert sorted(off_runs) == [1, 3] and sorted(on_runs) == [2, 5]
    summary = s.stay_summary(off_runs, 4)
    assert summary == {"count": 2, "mean": 0.5, "median": 0.5, "p90": pytest.approx(0.7)}
    assert s.stay_summary([], 4)["mean"] is None


def test_table_gives_the_change_against_the_control():
    def point(inp, value, camera):
        return {"angle_deg": 45.0, "input": inp, "value": value,
                "rfsa_straight_percent": [9.0, 10.0, 11.0, 10.0],
                "rfsa_camera_percent": camera, "off_floor_percent": [16.0] * 4,
                "stays_off_floor_revolutions": {"mean": 1.5, "p90": 3.0},
                "stays_on_floor_revolutions": {"mean": 0.8}, "never_on_floor_percent": 2.0}
    with_memory = point("sliding_sphere_sphere", 0.5, [15.0, 16.0, 17.0, 16.0])
    with_memory["exposure_memory"] = [0.4, 0.25, 0.1]
    rows = s.table_rows([with_memory, point(s.CONTROL, None, [13.0, 13.0, 13.0, 13.0])])
    assert rows[0][1] == s.CONTROL and rows[0][7] == 0.0
    r = dict(zip(s.TABLE_COLUMNS, rows[1], strict=True))
    assert r["rfsa_straight_percent"] == 10.0
    assert r["rfsa_straight_sd"] == pytest.approx(np.sqrt(0.5))
    assert r["camera_minus_control_pp"] == pytest.approx(3.0)
    assert (r["exposure_memory_1rev"], r["exposure_memory_3rev"]) == (0.4, 0.1)
    control = dict(zip(s.TABLE_COLUMNS, rows[0], strict=True))
    assert control["exposure_memory_1rev"] is None          # a point measured before it


def test_memory_of_the_measured_dumps():
    """Per measured revolution of DUMPS_PER_REVOLUTION dumps the exposure, and
    its correlation 1..3 revolutions apart: half the bed fixed on the floor,
    half fixed off, stays remembered (1)."""
    n = 10
    off = np.zeros((s.MEASURE_REVOLUTIONS * s.DUMPS_PER_REVOLUTION, n), dtype=bool)
    off[:, : n // 2] = True
    off[::3, 0] = False                                  # one particle drifts a little
    memory = s.memory_of(off)
    assert len(memory) == s.MEASURE_REVOLUTIONS - 1
    assert all(0.9 < m <= 1.0 for m in memory)


def test_figure_shows_each_point_beside_the_control(tmp_path):
    from postprocess.plots import plot_sensitivity
    png = plot_sensitivity({45.0: [("control", 13.8, 0.5, 0.47, 1.0),
                                   ("sliding 0.5", 17.4, 1.1, 0.51, 1.12)]},
                           tmp_path / "s.png", {45.0: 16.8})
    rows = png.with_suffix(".csv").read_text().splitlines()
    assert rows[0] == ("angle_deg,point,rfsa_camera_percent,sd_percent,"
                       "stay_off_floor_mean_rev,stay_off_floor_p90_rev")
    assert rows[1:] == ["45.0,control,13.8,0.5,0.47,1.0", "45.0,sliding 0.5,17.4,1.1,0.51,1.12"]


def _camera_point(angle, inp, value, camera):
    return {"angle_deg": angle, "input": inp, "value": value, "rfsa_camera_percent": [camera] * 4}


def test_calibration_fits_one_value_for_all_angles():
    """Piecewise linear between the points (Table A1's 0.3 is the control's):
    at 0.35 the deviations are -1 and -0.2 pp (cost 1.04), at 0.40 0 and
    +0.8 pp (0.64), at 0.45 +1 and +1.8 pp: 0.40 with 16 and 31 %."""
    points = [_camera_point(45.0, s.CONTROL, None, 14.0), _camera_point(90.0, s.CONTROL, None, 29.0)]
    for mu, a, b in ((0.2, 10.0, 25.0), (0.5, 18.0, 33.0)):
        points += [_camera_point(45.0, "sliding_sphere_sphere", mu, a),
                   _camera_point(90.0, "sliding_sphere_sphere", mu, b)]
    points.append(_camera_point(60.0, s.CONTROL, None, 20.0))   # no values at 60: not fitted
    c = s.calibrate(points, {45.0: 16.0, 60.0: 25.1, 90.0: 30.2})
    assert c.value == pytest.approx(0.4) and c.angles == (45.0, 90.0)
    assert c.predicted == pytest.approx((16.0, 31.0)) and c.targets == (16.0, 30.2)
    with pytest.raises(CaseError, match="no angle has the control and two values"):
        s.calibrate(points[:3], {45.0: 16.0})


def test_the_calibrated_variant_is_the_fit_of_the_committed_points():
    c = s.calibrate(s.read_points(), s.table_a2_rfsa())
    assert p.CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION == pytest.approx(c.value)
    assert p.MECHANICS["calibrated"] == (f"sphere_sphere.sliding_friction={c.value:g}",)


def test_the_calibration_table_puts_both_variants_beside_table_a2():
    def point(angle, value, straight, camera):
        return {"angle_deg": angle, "input": "mechanics", "value": value,
                "rfsa_straight_percent": [straight] * 4, "rfsa_camera_percent": [camera] * 4}
    rows = s.calibration_rows([point(45.0, "paper", 9.0, 13.0), point(45.0, "calibrated", 12.0, 16.0),
                               point(0.0, "calibrated", 2.0, 4.0)],          # 0: no paper yet
                              {0.0: 2.5, 45.0: 16.8})
    assert rows == [[45.0, 16.8, 9.0, 13.0, 12.0, 16.0, pytest.approx(-3.8), pytest.approx(-0.8)]]
