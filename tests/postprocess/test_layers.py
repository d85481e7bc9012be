"""Layers of a multilayer bed (postprocess/layers.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from postprocess.layers import layer_index, layer_means

R = 0.01


def test_close_packed_layers_are_found():
    pitch = 2 * R * math.sqrt(2 / 3)
    z = np.array([R, R + 0.001, R + pitch, R + pitch - 0.004, R + 2 * pitch, R + 2 * pitch + 0.005])
    assert list(layer_index(z, np.full(6, R))) == [0, 0, 1, 1, 2, 2]
    # a sphere slightly sunk into the floor is still in layer 0
    assert layer_index(np.array([R - 1e-4]), np.array([R]))[0] == 0


def test_layer_means():
    T = np.array([340.0, 338.0, 310.0, 300.0])
    m = layer_means(T, np.array([0, 0, 1, 3]), 3)
    assert m == pytest.approx([339.0, 310.0, 300.0])   # the particle above the top band: the top
    assert np.isnan(layer_means(T, np.array([0, 0, 0, 0]), 2)[1])    # an empty layer


def test_covered_by_the_plugins_rule():
    """A particle is covered by one in contact rising more than 30 deg from it:
    placed by hand at 31 and 29 deg, straight above, level and out of reach."""
    from postprocess.layers import covered
    d = 2 * R * (1 - 1e-4)                     # centre distance of touching spheres
    def at(angle_deg, base):
        a = math.radians(angle_deg)
        return (base[0] + d * math.cos(a), base[1], base[2] + d * math.sin(a))
    A, B, C, D = (0.0, 0.0, R), (0.2, 0.0, R), (0.4, 0.0, R), (0.6, 0.0, R)
    pts = [A, at(31, A), B, at(29, B), C, at(90, C), D, (0.6, 0.0, R + 2.01 * R)]
    x, y, z = (np.array(v) for v in zip(*pts))
    got = covered(x, y, z, np.full(len(pts), R))
    assert list(got) == [True, False, False, False, True, False, False, False]


def _table_run(tmp_path, loss_share="exposed"):
    """A run directory with a 2-layer layers.csv and summary.json written by
    hand: bands that part by 1.5 K at 1 min, 0.8 / 0.9 / 0.3 K later."""
    import json

    from postprocess.case import read_case, write_case
    from postprocess.tables import write_csv
    from tests.postprocess.test_case import REFERENCE_STATE
    run = tmp_path / "beta45_layers2"
    run.mkdir()
    write_case(run, read_case(REFERENCE_STATE / "beta45_member0").replace(loss_share=loss_share))
    t = [0.0, 1.0, 2.0, 10.0, 15.0, 30.0, 100.0]
    bottom = [298.15, 303.0, 305.0, 314.0, 318.0, 325.0, 330.0]
    split = [0.0, 1.5, 0.8, 0.9, 0.7, 0.5, 0.3]
    seen = [0.0, -0.5, -0.02, -0.09, +0.04, 0.0, -0.01]      # visible - all; 1 min is too early
    rows = [[ti, b, b - s, (b - s / 2) + v, b - s / 2, 601, 530, 500]
            for ti, b, s, v in zip(t, bottom, split, seen)]
    write_csv(run / "layers.csv", ["t_min", "layer1_K", "layer2_K", "visible_from_above_K", "all_K",
                                   "visible_count", "exposed_count", "visible_and_exposed_count"], rows)
    series = [{"t_min": ti, "mean_surface_temperature_K": b - s / 2, "sigma_K": 0.01 * ti,
               "particles": 1212} for ti, b, s in zip(t, bottom, split)]
    (run / "summary.json").write_text(json.dumps({"series": series}))
    return run


def test_the_multilayer_table_row_from_its_tables(tmp_path):
    from postprocess.layers import layers_table_row
    row = layers_table_row(_table_run(tmp_path))
    assert row["layers"] == 2 and row["loss_share"] == "exposed"
    assert [row[f"mean_{w}min_K"] for w in (10, 15, 30, 100)] == pytest.approx(
        [313.55, 317.65, 324.75, 329.85])
    assert [row[f"sigma_{w}min_K"] for w in (10, 15, 30, 100)] == pytest.approx([0.1, 0.15, 0.3, 1.0])
    assert row["bottom_minus_top_first_K"] == pytest.approx(1.5)
    assert row["bottom_minus_top_first_min"] == 1.0
    assert row["bottom_minus_top_settled_max_K"] == pytest.approx(0.9)     # not 1.5 (1 min)
    assert row["visible_minus_all_K"] == pytest.approx(-0.09)              # signed, the largest in size
    assert row["visible_minus_all_min"] == 10.0
    assert (row["exposed"], row["visible"], row["particles"]) == (530, 601, 1212)


def test_the_multilayer_table_names_what_is_missing(tmp_path, capsys):
    from postprocess.layers import layers_table, layers_table_row
    from postprocess.tables import TableFormatError
    run = _table_run(tmp_path)
    out = layers_table([run], tmp_path / "t.csv")
    assert out.read_text().splitlines()[0].startswith("run,layers,loss_share,mean_10min_K")
    assert "| 2 | exposed | 313.55 / 317.65 / 324.75 / 329.85 |" in capsys.readouterr().out
    with pytest.raises(TableFormatError, match="no dump at 20 min for the mean"):
        layers_table_row(run, times=(20.0,))
    (run / "layers.csv").unlink()
    with pytest.raises(TableFormatError, match=r"layers\.csv: missing \(python -m postprocess layers"):
        layers_table_row(run)


def test_the_multilayer_table_skips_frames_without_a_value_and_refuses_short_tables(tmp_path):
    import csv

    from postprocess.layers import layers_table_row
    from postprocess.tables import TableFormatError, write_csv
    run = _table_run(tmp_path)
    with open(run / "layers.csv") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    body[3][1] = body[3][3] = "nan"            # 10 min: an empty bottom band, nothing in view
    write_csv(run / "layers.csv", header, body)
    row = layers_table_row(run)
    assert row["bottom_minus_top_settled_max_K"] == pytest.approx(0.8)   # 10 min (0.9) skipped
    assert row["visible_minus_all_K"] == pytest.approx(+0.04)           # 10 min (-0.09) skipped
    write_csv(run / "layers.csv", header, body[:2])                     # 0 and 1 min only
    with pytest.raises(TableFormatError, match="no frame with a bottom and a top band from 2 min"):
        layers_table_row(run, times=(1.0,))
    write_csv(run / "layers.csv", header, body[:-1])                    # stale: ends at 30 min
    with pytest.raises(TableFormatError, match="ends at 30 min.*at 100 min"):
        layers_table_row(run)
    write_csv(run / "layers.csv", header, [])
    with pytest.raises(TableFormatError, match="layers.csv: no rows"):
        layers_table_row(run)


def test_layered_runs_against_a_coupled_reference(tmp_path, capsys):
    """layers-against: replayed minus coupled at the chosen minutes, by hand:
    the replay's bands 0.2 K closer together and its mean 0.05 K below."""
    import json

    from postprocess.layers import layer_values, layers_against
    from postprocess.tables import TableFormatError, read_table
    (tmp_path / "c").mkdir()
    coupled = _table_run(tmp_path / "c")
    replay_dir = tmp_path / "r"
    replay_dir.mkdir()
    replayed = _table_run(replay_dir)
    rows = (replayed / "layers.csv").read_text().splitlines()
    edited = [rows[0]]
    for line in rows[1:]:
        v = [float(x) for x in line.split(",")]
        if v[0] > 0:
            v[1] -= 0.15            # bottom
            v[2] += 0.05            # top
            v[3] -= 0.05            # seen from above
        edited.append(",".join(repr(x) for x in v))
    (replayed / "layers.csv").write_text("\n".join(edited) + "\n")
    summary = json.loads((replayed / "summary.json").read_text())
    for s in summary["series"]:
        s["mean_surface_temperature_K"] -= 0.05 if s["t_min"] > 0 else 0.0
        s["sigma_K"] *= 2.0
    (replayed / "summary.json").write_text(json.dumps(summary))
    v = layer_values(coupled, (2.0, 10.0))
    assert v["bottom"] == pytest.approx([305.0, 314.0]) and v["top"] == pytest.approx([304.2, 313.1])
    path = layers_against(coupled, [replayed], times=(2.0, 10.0))
    t = read_table(path, ["t_min", "mean_minus_coupled_K", "sigma_minus_coupled_K",
                          "visible_minus_coupled_K", "bottom_minus_coupled_K",
                          "top_minus_coupled_K"])
    assert list(t["t_min"]) == [2.0, 10.0]
    assert t["mean_minus_coupled_K"] == pytest.approx([-0.05, -0.05])
    assert t["sigma_minus_coupled_K"] == pytest.approx([0.02, 0.1])
    assert t["visible_minus_coupled_K"] == pytest.approx([-0.05, -0.05])
    assert t["bottom_minus_coupled_K"] == pytest.approx([-0.15, -0.15])
    assert t["top_minus_coupled_K"] == pytest.approx([0.05, 0.05])
    assert "| beta45_layers2 | -0.05 / -0.05 | +0.02 / +0.10 |" in capsys.readouterr().out
    with pytest.raises(TableFormatError, match=r"no frame at 7 min"):
        layer_values(coupled, (7.0,))
