"""hearth-replay --checkpoint / --resume: a replay stopped and continued
from its last checkpoint is the replay that ran through, to the bit.

The hard case: cells (the nodes, orientations and the conduction's phase
travel with the checkpoint), particles re-assigned at every window start by
a seeded random draw (the generator's state travels too), and a ledger file
that a killed run left longer than its checkpoint.
"""
from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest

from tests.conftest import run_deck
from tests.liggghts_plugin.test_replay import CELLS, HEAT, bed_deck, replay

UNTIL = 6000          # four cycles of the 1000-step window after its end
STOP = 3700           # where the first part stops (not a window boundary)
EVERY = 1200          # checkpoint interval [steps]


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    """4 spheres in a turning box, 12 cells, the window (1000, 2000] recorded."""
    wd = tmp_path_factory.mktemp("resume")
    deck = bed_deck(wd, wiggle=True) + f"""
fix heat all heat/shells {HEAT} every 10 cells {CELLS} cell_every 20 record rec 1000 2000 record_positions 500
fix turn all move/mesh mesh box rotate origin 0 0 0 axis 0 0 1 period 0.05
run 1000
"""
    run = run_deck(deck, wd)
    assert run.returncode == 0, run.output
    return wd


def play(rec: Path, out: Path, *extra) -> str:
    (out / "dump").mkdir(parents=True, exist_ok=True)
    res = replay("--contacts", rec / "rec.contacts", "--state", rec / "rec.end.state",
                 "--out", out, "--dump-every", 500, "--ledger-every", 500,
                 "--stitch", "yes", "--spread", 0.5, "--seed", 3, *extra)
    assert res.returncode == 0, res.stdout + res.stderr
    return res.stdout


def test_a_resumed_replay_is_the_replay_run_through(recording, tmp_path):
    straight = tmp_path / "straight"
    play(recording, straight, "--until", UNTIL)
    parts = tmp_path / "parts"
    checkpoint = parts / "replay.checkpoint"
    play(recording, parts, "--until", STOP, "--checkpoint", checkpoint,
         "--checkpoint-every", EVERY)
    assert checkpoint.exists() and not (parts / "replay.checkpoint.part").exists()
    # as a killed run leaves it: the ledger still .part, with rows past the checkpoint,
    # and a dump past it
    ledger = parts / "ledger.replay.txt"
    ledger.rename(parts / "ledger.replay.txt.part")
    with open(parts / "ledger.replay.txt.part", "a") as f:
        f.write("4000 0.02 999 half a row\n")
    shutil.copy(parts / "dump" / "particles.3500.txt", parts / "dump" / "particles.4000.txt")
    out = play(recording, parts, "--until", UNTIL, "--resume", checkpoint,
               "--checkpoint", checkpoint, "--checkpoint-every", EVERY)
    assert f"resumed from {checkpoint} at step {STOP}" in out
    for step in range(2500, UNTIL + 1, 500):
        name = f"particles.{step}.txt"
        assert (parts / "dump" / name).read_bytes() == (straight / "dump" / name).read_bytes(), \
            step
    assert ledger.read_bytes() == (straight / "ledger.replay.txt").read_bytes()
    # the draws after the stop matter: another seed gives another replay there
    other = tmp_path / "other_seed"
    play(recording, other, "--until", UNTIL, "--seed", 4)
    name = f"particles.{UNTIL}.txt"
    assert (other / "dump" / name).read_bytes() != (straight / "dump" / name).read_bytes()


def test_merged_updates_resume_exactly_past_an_until_off_their_grid(recording, tmp_path):
    """--merge-updates: a run cut at an --until off the dump and ledger steps
    plays its last merged run in pieces, which a longer replay plays whole;
    so no checkpoint is kept there, and the last periodic one continues to
    the very replay that ran through.  A checkpoint at its --until (on the
    grid) resumed to that --until only closes the ledger."""
    def radial(out, *extra):
        (out / "dump").mkdir(parents=True, exist_ok=True)
        res = replay("--contacts", recording / "rec.contacts", "--state",
                     recording / "rec.end.state", "--out", out, "--dump-every", 500,
                     "--ledger-every", 500, "--radial", "yes", "--merge-updates", 7, *extra)
        assert res.returncode == 0, res.stdout + res.stderr
        return res.stdout
    straight, parts = tmp_path / "straight", tmp_path / "parts"
    radial(straight, "--until", UNTIL)
    checkpoint = parts / "ck"
    radial(parts, "--until", 3730, "--checkpoint", checkpoint, "--checkpoint-every", EVERY)
    out = radial(parts, "--until", UNTIL, "--resume", checkpoint)
    at = int(re.search(r"resumed from .* at step (\d+)", out).group(1))
    assert 3600 <= at < 3730                # the periodic one: the first update after 3 x 1200
    for step in range(2500, UNTIL + 1, 500):
        name = f"particles.{step}.txt"
        assert (parts / "dump" / name).read_bytes() == (straight / "dump" / name).read_bytes()
    assert (parts / "ledger.replay.txt").read_bytes() == \
        (straight / "ledger.replay.txt").read_bytes()
    # at --until on the grid the checkpoint is kept; resumed there, the ledger is closed as it was
    done = tmp_path / "done"
    radial(done, "--until", 5000, "--checkpoint", done / "ck", "--checkpoint-every", EVERY)
    ledger = (done / "ledger.replay.txt").read_bytes()
    out = radial(done, "--until", 5000, "--resume", done / "ck")
    assert "at step 5000" in out and (done / "ledger.replay.txt").read_bytes() == ledger


def test_resume_errors(recording, tmp_path):
    out = tmp_path / "run"
    checkpoint = out / "replay.checkpoint"
    play(recording, out, "--until", 2600, "--checkpoint", checkpoint, "--checkpoint-every", EVERY)
    base = ["--contacts", recording / "rec.contacts", "--state", recording / "rec.end.state",
            "--out", out, "--dump-every", 500, "--ledger-every", 500, "--stitch", "yes",
            "--spread", 0.5]
    for args, message in (
            ([*base, "--seed", 4, "--until", UNTIL, "--resume", checkpoint],
             "the checkpoint is of another replay: '--seed 3' there, '--seed 4' here"),
            ([*base, "--seed", 3, "--until", 2500, "--resume", checkpoint],
             "--until 2500 is before the checkpoint's step 2600"),
            ([*base, "--seed", 3, "--until", UNTIL, "--checkpoint", checkpoint],
             "--checkpoint needs --checkpoint-every N"),
            ([*base, "--seed", 3, "--until", UNTIL, "--checkpoint-every", 10],
             "--checkpoint-every needs --checkpoint FILE"),
            ([*base, "--seed", 3, "--until", UNTIL, "--resume", recording / "rec.end.state"],
             "not a HEARTH-RESUMEFM file")):
        res = replay(*args)
        assert res.returncode in (1, 2) and message in res.stderr, (message, res.stderr)
    # a recording made again under the same name is not continued
    state = recording / "rec.end.state"
    stat = state.stat()
    os.utime(state, (stat.st_atime, stat.st_mtime + 10))
    try:
        res = replay(*base, "--seed", 3, "--until", UNTIL, "--resume", checkpoint)
        assert res.returncode == 1 and "the checkpoint is of another replay" in res.stderr
        assert "rec.end.state (" in res.stderr and "modified" in res.stderr, res.stderr
    finally:
        os.utime(state, (stat.st_atime, stat.st_mtime))
    (out / "ledger.replay.txt").unlink()
    res = replay(*base, "--seed", 3, "--until", UNTIL, "--resume", checkpoint)
    assert res.returncode == 1 and "nor" in res.stderr and "is there to continue" in res.stderr


# ------------------------------------------------------------ a fed floor

@pytest.fixture(scope="module")
def fed_recording(tmp_path_factory) -> Path:
    """The steadily fed plate of test_replay_open.py, its window recorded."""
    from tests.liggghts_plugin import test_replay_open as op
    wd = tmp_path_factory.mktemp("fed_resume")
    rec = f" record rec {op.WINDOW_START} {op.STEADY_STEPS} record_positions {op.EVERY}"
    run = run_deck(op.steady_deck(wd, rec), wd)
    assert run.returncode == 0, run.output[-3000:]
    # a feed stream at 330 K: the rows taken travel with the checkpoint too
    from tests.liggghts_plugin import test_heat_shells_feed as fed
    log = fed.discharge_log(wd / "discharged.txt")
    with open(wd / "stream.txt", "w") as f:
        for k in range(400):
            f.write(f"{k} 0 {k + 1} 0 0 330 330 {float(log[0, 7])!r} {float(log[0, 8])!r} 1 "
                    f"{fed.N} " + " ".join([f"{330 + 0.01 * k!r}"] * fed.N) + "\n")
    return wd


def play_fed(rec: Path, out: Path, *extra) -> str:
    from tests.liggghts_plugin import test_replay_open as op
    (out / "dump").mkdir(parents=True, exist_ok=True)
    res = replay("--contacts", rec / "rec.contacts", "--state", rec / "rec.start.state",
                 "--out", out, "--dump-every", op.EVERY, "--ledger-every", 2 * op.EVERY,
                 "--feed-stream", rec / "stream.txt", *extra)
    assert res.returncode == 0, res.stdout + res.stderr
    return res.stdout


FED_OUTPUTS = ("ledger.replay.txt", "discharge_log.txt", "join_log.txt")


def test_a_resumed_fed_replay_is_the_replay_run_through(fed_recording, tmp_path):
    """A fed floor's replay stopped in its second cycle (after a wrap, the
    particles renumbered, stream rows taken) and continued: the discharge
    log, join log, ledger and dumps byte for byte as the replay that ran
    through, also when the killed run left its logs longer than its
    checkpoint; continued to the same --until, the outputs of the part that
    reached it."""
    from tests.liggghts_plugin import test_replay_open as op
    length = op.STEADY_STEPS - op.WINDOW_START
    until, stop, every = op.WINDOW_START + 3 * length, op.WINDOW_START + length + 23_500, 9_000
    straight = tmp_path / "straight"
    out = play_fed(fed_recording, straight, "--until", until)
    assert "cyclically" in out
    cycles = int(re.search(r"after (\d+) cycles", out).group(1))
    assert cycles >= 2
    parts = tmp_path / "parts"
    checkpoint = parts / "replay.checkpoint"
    play_fed(fed_recording, parts, "--until", stop, "--checkpoint", checkpoint,
             "--checkpoint-every", every)
    assert checkpoint.exists()
    # the same --until again: the part's outputs, its row at --until included
    reached = {n: (parts / n).read_bytes() for n in FED_OUTPUTS}
    again = play_fed(fed_recording, parts, "--until", stop, "--resume", checkpoint,
                     "--checkpoint", checkpoint, "--checkpoint-every", every)
    assert f"resumed from {checkpoint} at step" in again
    assert {n: (parts / n).read_bytes() for n in FED_OUTPUTS} == reached
    assert stop % (2 * op.EVERY) != 0        # that row is off the ledger's cadence
    # as a killed run leaves it: every output still .part, each longer than the checkpoint
    for name in FED_OUTPUTS:
        (parts / name).rename(parts / f"{name}.part")
        with open(parts / f"{name}.part", "a") as f:
            f.write("999999 half a row\n")
    out = play_fed(fed_recording, parts, "--until", until, "--resume", checkpoint,
                   "--checkpoint", checkpoint, "--checkpoint-every", every)
    assert "resumed from" in out and f"after {cycles} cycles" in out
    for name in FED_OUTPUTS:
        assert (parts / name).read_bytes() == (straight / name).read_bytes(), name
    dumps = sorted(p.name for p in (straight / "dump").glob("particles.*.txt"))
    later = [d for d in dumps if int(d.split(".")[1]) > stop]
    assert len(later) > 10
    for name in later:
        assert (parts / "dump" / name).read_bytes() == (straight / "dump" / name).read_bytes(), \
            name
    # the stream's rows were taken on both sides of the stop
    joins = [ln.split() for ln in (straight / "join_log.txt").read_text().splitlines()
             if not ln.startswith("#")]
    assert any(int(j[0]) < stop for j in joins) and any(int(j[0]) > stop for j in joins)


def test_fed_and_batch_checkpoints_are_not_crossed(fed_recording, recording, tmp_path):
    """A batch replay's checkpoint given to a fed floor's replay is refused,
    naming what differs."""
    batch = tmp_path / "batch"
    play(recording, batch, "--until", 2500, "--checkpoint", batch / "c", "--checkpoint-every",
         1000)
    (tmp_path / "fed" / "dump").mkdir(parents=True)
    res = replay("--contacts", fed_recording / "rec.contacts", "--state",
                 fed_recording / "rec.start.state", "--out", tmp_path / "fed", "--until", 80000,
                 "--resume", batch / "c")
    assert res.returncode == 1
    assert "the checkpoint is of another replay" in res.stderr


def test_a_fed_checkpoint_within_the_recordings_does_not_continue_past_them(fed_recording,
                                                                            tmp_path):
    """A fed floor's replay to an --until within its recordings plays them as
    recorded; one past them cycles from an earlier end: a checkpoint of the
    first cannot continue as the second, and says so."""
    from tests.liggghts_plugin import test_replay_open as op
    out = tmp_path / "within"
    checkpoint = out / "c"
    play_fed(fed_recording, out, "--until", op.STEADY_STEPS - 5000, "--checkpoint", checkpoint,
             "--checkpoint-every", 10000)
    res = replay("--contacts", fed_recording / "rec.contacts", "--state",
                 fed_recording / "rec.start.state", "--out", out, "--dump-every", op.EVERY,
                 "--ledger-every", 2 * op.EVERY, "--feed-stream", fed_recording / "stream.txt",
                 "--until", 2 * op.STEADY_STEPS, "--resume", checkpoint)
    assert res.returncode == 1
    assert "the checkpoint's replay played the recordings as recorded, this one plays the " \
           "cycle from step" in res.stderr, res.stderr


def test_a_fed_resume_within_the_recordings_keeps_the_default_cadence(fed_recording, tmp_path):
    """No --ledger-every: the rows' default cadence is the recordings' (not
    --until, which a resume may change), so a part to U1 continued to U2
    has the rows of a replay straight to U2."""
    from tests.liggghts_plugin import test_replay_open as op

    def run(out, until, *extra):
        res = replay("--contacts", fed_recording / "rec.contacts", "--state",
                     fed_recording / "rec.start.state", "--out", out, "--until", until,
                     "--feed-stream", fed_recording / "stream.txt", *extra)
        assert res.returncode == 0, res.stdout + res.stderr
    u1, u2 = op.WINDOW_START + 20_000, op.WINDOW_START + 45_000
    run(tmp_path / "straight", u2)
    parts = tmp_path / "parts"
    run(parts, u1, "--checkpoint", parts / "c", "--checkpoint-every", 7_000)
    run(parts, u2, "--resume", parts / "c", "--checkpoint", parts / "c", "--checkpoint-every",
        7_000)
    for name in FED_OUTPUTS:
        assert (parts / name).read_bytes() == (tmp_path / "straight" / name).read_bytes(), name
