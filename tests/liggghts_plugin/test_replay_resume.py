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
