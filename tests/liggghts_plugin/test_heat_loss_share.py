"""fix heat/shells heat_loss_share: the bed-wide alpha*A over
every particle, or over the particles no other particle covers, coupled and
replayed."""
from __future__ import annotations

import numpy as np
import pytest

from cases import parameters as p
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd
from tests.liggghts_plugin.test_replay import replay

R = hd.PARTICLE_RADIUS
N = p.SHELLS
HEAT = (f"initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} "
        f"gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY}")
ALPHA_A, T_AMBIENT = 0.4, 250.0
LOSS = 3          # f_heat_flows column of the loss with no walls: pp H_c, pp H_g, loss, ...


def stacked_deck(share: str, record: bool = False, record_from: int = 100) -> str:
    """Four floating spheres (no gravity, no walls): 1 alone, 2 with 3 resting
    on it (straight above, pressed by 0.1 % of R) and 4 beside it (level)."""
    overlap = 1e-3 * R
    atoms = [(-0.04, 0, 0.015), (0, 0, 0.015), (0, 0, 0.015 + 2 * R - overlap),
             (2 * R - overlap, 0, 0.015)]
    create = "\n".join(f"create_atoms 1 single {x:.15g} {y:.15g} {z:.15g} units box"
                       for x, y, z in atoms)
    rec = f" record rec {record_from} 400" if record else ""
    return hd.header(dt=0.01) + f"""
{create}
set group all diameter {2 * R} density {p.POM.density}
fix heat all heat/shells {HEAT} every 10 heat_loss {ALPHA_A} {T_AMBIENT} heat_loss_share {share}{rec}
dump d all custom 10 loss.*.dump id f_heat_flows[{LOSS}] {hd.shell_columns('heat', N)}
dump_modify d format {hd.precise_format(1 + N)}
run 400
"""


@pytest.mark.parametrize("share, expected", [("all", [1 / 4, 1 / 4, 1 / 4, 1 / 4]),
                                             ("exposed", [1 / 3, 0.0, 1 / 3, 1 / 3])])
def test_loss_goes_to_the_particles_the_share_names(tmp_path, share, expected):
    run = run_deck(stacked_deck(share), tmp_path)
    assert run.returncode == 0, run.output
    f = read_dump(tmp_path / "loss.400.dump")[0].sorted_by_id()
    T_s = f[f"f_heat_shells[{N}]"]
    loss = f[f"f_heat_flows[{LOSS}]"]
    for i, share_i in enumerate(expected):       # g_i (T_s,i - T_ambient), by hand
        assert loss[i] == pytest.approx(ALPHA_A * share_i * (T_s[i] - T_AMBIENT), rel=1e-9, abs=1e-15)
    assert loss.sum() > 0.9 * ALPHA_A * (T_s.min() - T_AMBIENT)


def test_exposure_is_recorded_and_replayed(tmp_path):
    run = run_deck(stacked_deck("exposed", record=True), tmp_path)
    assert run.returncode == 0, run.output
    out = tmp_path / "replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", 400, "--out", out, "--dump-every", 100)
    assert res.returncode == 0, res.stdout + res.stderr
    c = read_dump(tmp_path / "loss.400.dump")[0].sorted_by_id()
    r = read_dump(out / "dump" / "particles.400.txt")[0].sorted_by_id()
    for k in range(1, N + 1):
        assert np.max(np.abs(c[f"f_heat_shells[{k}]"] - r[f"f_heat_shells[{k}]"])) < 1e-9
    assert c[f"f_heat_shells[{N}]"][1] > c[f"f_heat_shells[{N}]"][0] + 1e-3   # the covered one keeps warm


def test_an_exposed_recording_replays_the_share_over_all(tmp_path):
    """The same mechanics, the other reading: recorded with the exposure from
    t = 0 and replayed with --loss-share all, it is the coupled run with all."""
    rec_dir, all_dir = tmp_path / "exposed", tmp_path / "all"
    for d, deck in ((rec_dir, stacked_deck("exposed", record=True, record_from=0)),
                    (all_dir, stacked_deck("all"))):
        d.mkdir()
        run = run_deck(deck, d)
        assert run.returncode == 0, run.output
    out = tmp_path / "replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", rec_dir / "rec.contacts", "--state", rec_dir / "rec.start.state",
                 "--until", 400, "--out", out, "--dump-every", 100, "--loss-share", "all")
    assert res.returncode == 0, res.stdout + res.stderr
    c = read_dump(all_dir / "loss.400.dump")[0].sorted_by_id()
    e = read_dump(rec_dir / "loss.400.dump")[0].sorted_by_id()
    r = read_dump(out / "dump" / "particles.400.txt")[0].sorted_by_id()
    for k in range(1, N + 1):
        assert np.max(np.abs(c[f"f_heat_shells[{k}]"] - r[f"f_heat_shells[{k}]"])) < 1e-9
    # the two readings differ where the test can see it: the covered particle
    assert abs(e[f"f_heat_shells[{N}]"][1] - c[f"f_heat_shells[{N}]"][1]) > 1e-3


def test_a_recording_over_all_cannot_replay_the_exposed_share(tmp_path):
    run = run_deck(stacked_deck("all", record=True), tmp_path)
    assert run.returncode == 0, run.output
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", 400, "--out", tmp_path, "--loss-share", "exposed")
    assert res.returncode == 2
    assert "--loss-share exposed" in res.stderr and "heat_loss_share all" in res.stderr
