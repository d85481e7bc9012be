"""A fed floor replayed through cases.run (--feed-rate R --replay,
cases/fed_replay.py): coupled from t = 0 until steady and through the
window, all recorded; hearth-replay from t = 0 to the end."""
from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from postprocess.case import read_case
from postprocess.discharge import read_discharge_log
from postprocess.ledger import read_ledger
from tests.cases.conftest import FAST
from tests.conftest import REPO, run_case

FEED = 20.0            # particles/s
ARGS = [*FAST, "--particles", "40", "--inclination", "outward", "--feed-rate", str(FEED),
        "--feed-temperature", "300",
        "--replay", "--min-revolutions", "2", "--max-revolutions", "3"]


@pytest.fixture(scope="module")
def replayed(tmp_path_factory):
    out = tmp_path_factory.mktemp("fedreplay") / "beta45_fed_replayed"
    proc = run_case(*ARGS, "--minutes", "0.15", "--window-revolutions", "2", "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out


def _by_particle(log) -> np.ndarray:
    rows = np.column_stack([log.step, log.tag, log.step_seen, log.T_surface_K, log.T_mean_K])
    return rows[np.lexsort((rows[:, 1], rows[:, 0]))]


def test_the_replay_is_the_coupled_run_where_that_ran(replayed):
    """To the window's end: the ledger as the coupled deck's (its file has 6
    digits), the same particles discharged at the same steps with the same
    temperatures; then the floor goes on, each particle once."""
    spec = read_case(replayed)
    info = spec.replay
    # the replay is the coupled run to the end of its cycle (the ledger's header)
    header = (replayed / "ledger.txt").read_text().splitlines()[0]
    start, end = map(int, re.search(r"cycled steps (\d+)\.\.(\d+)", header).groups())
    assert info.window[0] <= start < end <= info.window[1]
    assert info.steady and info.steady_revolution >= 2
    assert info.assignment == "stitched" and info.recordings[-1] == "replay/window.contacts"
    assert info.recordings[0] == "replay/segment.0.contacts"
    coupled = read_ledger(replayed / "replay" / "coupled.ledger.txt")
    ledger = read_ledger(replayed / "ledger.txt")
    assert ledger["t_min"][-1] * 60 == pytest.approx(spec.minutes * 60)
    n = int(np.sum(np.rint(coupled["t_min"] * 60 / spec.time_step_s) <= end))
    coupled = {k: v[:n] for k, v in coupled.items()}
    assert np.allclose(ledger["t_min"][:n], coupled["t_min"])
    for k in ("particles_charged", "particles_gone"):
        assert np.array_equal(ledger[k][:n], coupled[k]), k
    for k in ("E_walls_gas_J", "E_charged_J", "E_gone_J", "E_stored_J", "E_loss_J"):
        # the deck's ledger file has 6 significant digits
        assert np.allclose(ledger[k][:n], coupled[k], rtol=1e-5, atol=1e-9), k
    assert np.max(np.abs(ledger["E_closure_J"])) < 1e-9 * np.max(np.abs(ledger["E_stored_J"]))
    log = _by_particle(read_discharge_log(replayed / "discharged.txt"))
    first = _by_particle(read_discharge_log(replayed / "replay" / "coupled.discharged.txt"))
    first = first[first[:, 0] <= end]
    assert len(first) >= 5
    mine = log[log[:, 0] <= end]
    assert np.array_equal(mine[:, :3], first[:, :3])
    assert np.max(np.abs(mine[:, 3:] - first[:, 3:])) < 1e-9
    later = log[log[:, 0] > end]
    assert len(later) >= 3
    pairs = {(int(t), int(s)) for t, s in log[:, 1:3]}
    assert len(pairs) == len(log)                       # each particle once
    # the cycle charges at the recorded window's rate (LIGGGHTS' own, a little
    # under the nominal FEED here)
    steps = np.rint(ledger["t_min"] * 60 / spec.time_step_s)
    def charged(step):
        return float(np.interp(step, steps, ledger["particles_charged"]))
    rate = (charged(end) - charged(start)) / (end - start)
    cycled = charged(steps[-1]) - charged(end)
    assert cycled == pytest.approx(rate * (steps[-1] - end), abs=3)
    assert rate / spec.time_step_s == pytest.approx(FEED, rel=0.2)
    assert (replayed / "summary.json").is_file()
    proc = subprocess.run([sys.executable, "-m", "postprocess", "continuous", str(replayed),
                           "--from-min", f"{end * spec.time_step_s / 60:.4f}"], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    text = (replayed / "replay.log").read_text()
    assert "replayed to" in text and "WARNING" not in text
    # cycled, the floor holds what it held in the recorded window
    held = spec.bed.particles + ledger["particles_charged"] - ledger["particles_gone"]
    window = held[(steps > start) & (steps <= end)].mean()
    assert held[steps > end].mean() == pytest.approx(window, rel=0.2)


@pytest.mark.parametrize("args,message", [
    (["--cells", "12"], "the fed floor's replay is radial only"),
    (["--window-realisations", "2"], "cycles its own window"),
    (["--merge-updates", "5"], "plays update by update"),
])
def test_what_the_fed_replay_does_not_do_is_named(tmp_path, args, message):
    proc = run_case(*ARGS, "--minutes", "0.15", *args, "--out", str(tmp_path / "bad"))
    assert proc.returncode != 0 and message in proc.stderr, proc.stderr[-2000:]


def test_a_thermal_variant_on_the_same_mechanics(replayed, tmp_path):
    """cases.fed_replay.fed_variant: the floor's recordings replayed at another
    gas temperature and from a stream (the furnace's sweeps after the first):
    the same particles charged and gone at every row, the loss term against
    the new reference, the charged heat the stream's, the ledger closed; a
    stream too short for the floor's charge is refused before anything runs."""
    from cases import parameters as p
    from cases.casedir import CaseError
    from cases.fed_replay import fed_variant
    spec = read_case(replayed)
    base = read_ledger(replayed / "ledger.txt")
    charged = int(base["particles_charged"][-1])
    stream = tmp_path / "stream.txt"
    T_in = 330.0
    mass, radius = p.sphere_mass(), p.PARTICLE_DIAMETER / 2
    with open(stream, "w") as f:
        for k in range(charged + 5):
            f.write(f"{k} 0 {k + 1} 0 0 {T_in} {T_in} {mass!r} {radius!r} 1 {spec.shells} "
                    + " ".join([f"{T_in}"] * spec.shells) + "\n")
    out = tmp_path / "variant"
    assert fed_variant(replayed, out, ambient_K=320.0, stream=stream) == 0
    v = read_case(out)
    assert v.conditions.T_ambient_K == 320.0 and v.feed.stream and v.feed.temperature_K is None
    assert v.replay.variant_of == str(replayed.resolve())
    ledger = read_ledger(out / "ledger.txt")
    for k in ("particles_charged", "particles_gone"):
        assert np.array_equal(ledger[k], base[k]), k
    c = mass * p.POM.heat_capacity * spec.heat_capacity_factor
    initial_charged = 0.0                       # the initial bed is no charge
    assert ledger["E_charged_J"][-1] == pytest.approx(
        initial_charged + charged * c * (T_in - spec.conditions.T_initial_K), rel=1e-9)
    assert np.max(np.abs(ledger["E_closure_J"])) < 1e-9 * np.max(np.abs(ledger["E_stored_J"]))
    assert (out / "summary.json").is_file()
    # the gas alone warmer: the same charge, less lost to it
    warm = tmp_path / "warm"
    assert fed_variant(replayed, warm, ambient_K=320.0) == 0
    w = read_ledger(warm / "ledger.txt")
    assert np.allclose(w["E_charged_J"], base["E_charged_J"], rtol=1e-5)
    assert w["E_loss_J"][-1] < 0.8 * base["E_loss_J"][-1]
    short = tmp_path / "short.txt"
    short.write_text("".join(stream.read_text().splitlines(keepends=True)[:5]))
    with pytest.raises(CaseError, match="give a longer stream"):
        fed_variant(replayed, tmp_path / "refused", stream=short)
    assert not (tmp_path / "refused").exists()


def test_the_validation_table_judges_the_cycled_replay(replayed):
    """cases.validation.fed_replay: a replayed run is read only where its
    replay cycles (before, it is the coupled run itself); the criterion by
    hand: coupled 10, 12, 13 (mean 11.667, spread 3): 14 passes (2.33),
    15 fails (3.33)."""
    from cases.validation import fed_replay as fv
    info = read_case(replayed).replay
    dt = read_case(replayed).time_step_s
    cycled = fv.cycled_from_s(replayed)
    assert info.window[0] * dt < cycled <= info.window[1] * dt + 1e-12
    with pytest.raises(fv.FedReplayError, match="plays its recordings as recorded"):
        fv.floor_window(replayed, 0.0, replayed=True)
    later = fv.floor_window(replayed, cycled / 60, replayed=True)
    assert later.discharged >= 10 and later.values["hold_up"] > 0
    names = [q for q, _ in fv.QUANTITIES]

    def window(value):
        return fv.FloorWindow(replayed.with_name(f"v{value}"), dict.fromkeys(names, value),
                              dict.fromkeys(names, 0.1), 100)
    rows = fv.comparison_rows([window(10.0), window(12.0), window(13.0)],
                              [window(14.0), window(15.0)])
    first = [r for r in rows if r[0] == names[0]]
    assert [r[-4] for r in first] == ["v14.0", "v15.0"]
    assert [r[-1] for r in first] == ["pass", "fail"]
    assert first[0][4] == "11.67" and first[0][5] == "3"


def test_a_fed_floor_records_a_longer_window_by_default(replayed, tmp_path):
    """--window-revolutions defaults to FED_WINDOW_REVOLUTIONS on a fed floor
    (its hold-up wanders; VALIDATION.md) and WINDOW_REVOLUTIONS on a batch
    one, also when a fed case is resumed (its record says it is fed, not
    --feed-rate); given, it is taken as given."""
    from cases.replay import FED_WINDOW_REVOLUTIONS, WINDOW_REVOLUTIONS
    from cases.run import case_from_args, parser
    assert FED_WINDOW_REVOLUTIONS == 16 and WINDOW_REVOLUTIONS == 8
    for extra, expected in ((["--feed-rate", "5"], FED_WINDOW_REVOLUTIONS), ([], WINDOW_REVOLUTIONS),
                            (["--feed-rate", "5", "--window-revolutions", "3"], 3)):
        args = parser().parse_args(["--angle", "45", "--mode", "loss", "--minutes", "1", "--replay",
                                    "--out", str(tmp_path / "x"), *extra])
        _, options, _ = case_from_args(args)
        assert options.replay.window_revolutions == expected, extra
    args = parser().parse_args(["--angle", "45", "--mode", "loss", "--minutes", "0.15", "--replay",
                                "--resume", "--out", str(replayed)])
    _, options, _ = case_from_args(args)
    assert options.replay.window_revolutions == FED_WINDOW_REVOLUTIONS


def test_a_variant_stopped_midway_resumes_from_its_checkpoint(replayed, tmp_path):
    """fed_variant(resume=True), as the furnace calls it for an unfinished
    floor: a variant whose replay stopped at a checkpoint (its own logged
    command to an earlier --until) continues to the ledger, discharge log,
    join log and dumps of the variant that ran through; another gas
    temperature starts again."""
    from cases.fed_replay import fed_variant
    from cases.replay import CHECKPOINT
    through, stopped = tmp_path / "through", tmp_path / "stopped"
    for out in (through, stopped):
        assert fed_variant(replayed, out, ambient_K=320.0) == 0
        assert not (out / CHECKPOINT).exists()
    cmd = (stopped / "replay.log").read_text().splitlines()[0].removeprefix("replaying: ").split()
    until = cmd.index("--until") + 1
    # past the recordings (their end: the window's), so that both parts cycle alike
    spec = read_case(replayed)
    half = (spec.replay.window[1] + int(cmd[until])) // 2 // spec.every * spec.every
    assert spec.replay.window[1] < half < int(cmd[until])
    cmd[until] = str(half)
    from cases import casedir
    from cases.casedir import REPLAY
    assert subprocess.run(casedir.launcher_command(cmd, program=REPLAY),
                          capture_output=True).returncode == 0
    assert (stopped / CHECKPOINT).exists()
    (stopped / "summary.json").unlink()
    assert fed_variant(replayed, stopped, ambient_K=320.0, resume=True) == 0
    assert "resumed from" in (stopped / "replay.log").read_text()
    assert not (stopped / CHECKPOINT).exists() and (stopped / "summary.json").exists()
    from postprocess.discharge import DISCHARGE_LOG, JOIN_LOG
    for name in ("ledger.txt", DISCHARGE_LOG, JOIN_LOG):
        assert (stopped / name).read_bytes() == (through / name).read_bytes(), name
    dumps = sorted((through / "dump").glob("particles.*.txt"))
    assert len(dumps) >= 2
    for f in dumps:
        assert (stopped / "dump" / f.name).read_bytes() == f.read_bytes(), f.name
    # stopped again with a checkpoint hearth-replay refuses (cut short): replayed anew
    assert subprocess.run(casedir.launcher_command(cmd, program=REPLAY),
                          capture_output=True).returncode == 0
    (stopped / "summary.json").unlink()
    (stopped / CHECKPOINT).write_bytes((stopped / CHECKPOINT).read_bytes()[:100])
    assert fed_variant(replayed, stopped, ambient_K=320.0, resume=True) == 0
    assert "resumed from" not in (stopped / "replay.log").read_text()
    for name in ("ledger.txt", DISCHARGE_LOG):
        assert (stopped / name).read_bytes() == (through / name).read_bytes(), name
    # stopped again, then asked for another gas temperature: not continued
    assert subprocess.run(casedir.launcher_command(cmd, program=REPLAY),
                          capture_output=True).returncode == 0
    assert fed_variant(replayed, stopped, ambient_K=321.0, resume=True) == 0
    assert "resumed from" not in (stopped / "replay.log").read_text()
    assert read_case(stopped).conditions.T_ambient_K == 321.0


def test_a_fed_case_stopped_in_its_replay_resumes_from_the_checkpoint(replayed, tmp_path):
    """python -m cases.run ... --feed-rate R --replay --resume: a case whose
    replay stopped at a checkpoint (its own logged command, in a copy of the
    case, to an --until past the recordings) continues from there to the
    ledger, discharge log and join log of the case that ran through."""
    import shutil

    from cases.replay import CHECKPOINT
    from postprocess.discharge import DISCHARGE_LOG, JOIN_LOG
    copy = tmp_path / replayed.name
    shutil.copytree(replayed, copy)             # the modification times kept
    line = next(ln for ln in (copy / "replay.log").read_text().splitlines()
                if "] replaying: " in ln)
    cmd = line.split("] replaying: ", 1)[1].replace(str(replayed), str(copy)).split()
    until = cmd.index("--until") + 1
    spec = read_case(copy)
    stop = (spec.replay.window[1] + int(cmd[until])) // 2 // spec.every * spec.every
    assert spec.replay.window[1] < stop < int(cmd[until])
    cmd[until] = str(stop)
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    assert (copy / CHECKPOINT).exists()
    (copy / "summary.json").unlink()
    proc = run_case(*ARGS, "--minutes", "0.15", "--window-revolutions", "2", "--out", str(copy),
                    "--resume")
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert f"resumed from {copy / CHECKPOINT} at step {stop}" in (copy / "replay.log").read_text()
    assert not (copy / CHECKPOINT).exists() and (copy / "summary.json").exists()
    def rows(path):            # the headers name the case's own paths
        return [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    for name in ("ledger.txt", DISCHARGE_LOG, JOIN_LOG):
        assert rows(copy / name) == rows(replayed / name), name
        assert len(rows(copy / name)) > 5, name
