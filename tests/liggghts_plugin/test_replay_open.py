"""The replay of a fed floor: fix heat/shells `record` on a floor whose
particles join and leave (an open recording), and build/hearth-replay.

The fixture is the fed plate of test_heat_shells_feed.py: particles charged
at the feed temperature roll down a heated plate, fall below the discharge
height and are deleted.  Replaying the very recording from its start must
give the coupled run's discharge log, ledger and dumps; cycling a window of
a steadily fed plate must keep the particle balance and the ledger closed
and give each new particle the residence the recorded ones had.
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from tests.conftest import run_deck
from tests.liggghts_plugin import test_heat_shells_feed as fed
from tests.liggghts_plugin.test_replay import frame, replay

EVERY = fed.EVERY
# the replay's ledger rows: step, t_min, T_mean, the plate, then the ledger
# (hearth_outputs.def): stored, closure, charged, gone, their counts
R_WALL, R_STORED, R_CLOSURE, R_CHARGED, R_GONE, R_NCHARGED, R_NGONE = 3, 8, 9, 11, 12, 13, 14
# the coupled thermo rows of fed.THERMO: step atoms inserted deleted, then the fix's
C_WALL, C_STORED, C_CLOSURE, C_CHARGED, C_GONE, C_NCHARGED, C_NGONE = 4, 5, 6, 7, 8, 9, 10
LOG_STATE = 11   # the discharge log's first state column


def ledger_rows(path) -> np.ndarray:
    return np.loadtxt(path, comments="#", ndmin=2)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_replay_of_a_fed_floor_is_the_coupled_run(tmp_path, nprocs):
    """The whole fed run recorded from step 0 and replayed: every discharge
    row (tag, steps, residence, temperatures, state), the join log, the
    ledger at every output and the shells in the dumps as the coupled
    fix's, 1e-9 K."""
    deck = fed.fed_deck(tmp_path, heat_extra=f" record rec 0 {fed.STEPS} record_positions {EVERY}"
                        f" join_log joins.txt")
    run = run_deck(deck, tmp_path, nprocs=nprocs)
    assert run.returncode == 0, run.output[-3000:]
    assert not list(tmp_path.glob("*.part"))
    out = tmp_path / "replay"
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", fed.STEPS, "--out", out, "--dump-every", EVERY,
                 "--ledger-every", EVERY)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "a fed floor" in res.stdout
    coupled = fed.discharge_log(tmp_path / "discharged.txt")
    replayed = fed.discharge_log(out / "discharge_log.txt")
    assert len(coupled) == fed.N0 + fed.INSERTED
    assert replayed.shape == coupled.shape
    assert np.array_equal(replayed[:, [0, 2, 3, 9, 10]], coupled[:, [0, 2, 3, 9, 10]])
    assert np.allclose(replayed[:, 4], coupled[:, 4], rtol=1e-12)              # residence
    assert np.max(np.abs(replayed[:, 5:7] - coupled[:, 5:7])) < 1e-9          # T_surface, T_mean
    assert np.max(np.abs(replayed[:, LOG_STATE:] - coupled[:, LOG_STATE:])) < 1e-9
    assert np.ptp(coupled[:, 6]) > 0.5                                        # they heated
    # the join logs: the fix's and the replay's rows alike (who joined when)
    joins = [[line for line in path.read_text().splitlines() if not line.startswith("#")]
             for path in (tmp_path / "joins.txt", out / "join_log.txt")]
    assert len(joins[0]) == fed.INSERTED and joins[1] == joins[0]
    thermo = fed.thermo_rows(run)
    rows = ledger_rows(out / "ledger.replay.txt")
    thermo = thermo[np.isin(thermo[:, 0], rows[:, 0])]
    assert len(thermo) == len(rows) == fed.STEPS // EVERY + 1
    for r, c in ((R_NCHARGED, C_NCHARGED), (R_NGONE, C_NGONE)):
        assert np.array_equal(rows[:, r], thermo[:, c])
    for r, c in ((R_WALL, C_WALL), (R_STORED, C_STORED), (R_CHARGED, C_CHARGED),
                 (R_GONE, C_GONE)):
        assert np.allclose(rows[:, r], thermo[:, c], rtol=1e-9, atol=1e-12), r
    assert np.max(np.abs(rows[:, R_CLOSURE])) < 1e-9 * np.max(np.abs(rows[:, R_WALL]))
    for step in (5000, 20000, 35000):
        c, c_shells = frame(tmp_path / f"feed.{step}.dump", "heat")
        r, r_shells = frame(out / "dump" / f"particles.{step}.txt", "heat")
        assert np.array_equal(c["id"], r["id"])
        assert np.allclose(c["x"], r["x"], rtol=0, atol=1e-8)
        assert np.max(np.abs(c_shells - r_shells)) < 1e-9


# A plate fed steadily: a particle every 0.1 s, each on the plate about 0.5 s.
STEADY_STEPS, WINDOW_START = 120000, 50000


def steady_deck(tmp, heat_extra: str) -> str:
    deck = fed.fed_deck(tmp, steps=STEADY_STEPS, heat_extra=heat_extra)
    return deck.replace(f"nparticles {fed.INSERTED} particlerate 40 insert_every 2500",
                        "nparticles 100000 particlerate 10 insert_every 5000")


def test_a_cycled_window_of_a_steady_fed_floor(tmp_path):
    """A window of a steadily fed plate cycled three times: in its first
    cycle the coupled run's rows; then each cycle discharges as many as the
    recorded window, with new ids, each once; the residence times as the
    recorded ones (a particle continues where it is: a wrong assignment
    would add or cut up to a whole passage); particles in = out + hold-up at
    every ledger row; the ledger closes; a feed stream charges exactly its
    rows' heat."""
    rec = f" record rec {WINDOW_START} {STEADY_STEPS} record_positions {EVERY}"
    run = run_deck(steady_deck(tmp_path, rec), tmp_path)
    assert run.returncode == 0, run.output[-3000:]
    coupled = fed.discharge_log(tmp_path / "discharged.txt")
    out = tmp_path / "replay"
    until = WINDOW_START + 4 * (STEADY_STEPS - WINDOW_START)
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", until, "--out", out, "--ledger-every", EVERY)
    assert res.returncode == 0, res.stdout + res.stderr
    header = (out / "ledger.replay.txt").read_text().splitlines()[0]
    start, end = map(int, re.search(r"cycled steps (\d+)\.\.(\d+)", header).groups())
    present0 = int(re.search(r"(\d+) particles at their ends", res.stdout).group(1))
    # the recording is played to the end of the cycle, its longest stretch
    # between two updates that hold alike particles, then that is cycled
    assert WINDOW_START <= start < end <= STEADY_STEPS
    assert end - start >= (STEADY_STEPS - WINDOW_START) / 2
    played = coupled[(coupled[:, 0] > WINDOW_START) & (coupled[:, 0] <= end)]
    recorded = coupled[(coupled[:, 0] > start) & (coupled[:, 0] <= end)]
    assert len(recorded) >= 10 and present0 >= 3
    log = fed.discharge_log(out / "discharge_log.txt")
    first = log[log[:, 0] <= end]
    assert np.array_equal(first[:, [0, 2, 3]], played[:, [0, 2, 3]])
    assert np.max(np.abs(first[:, 5:] - played[:, 5:])) < 1e-9
    assert len(np.unique(log[:, 2])) == len(log)                      # each particle once
    later = log[log[:, 0] > end]
    # those present at the recording's end go on with their tags, the rest are new
    assert not set(later[:, 2]) & set(coupled[:, 2])
    max_tag = fed.N0 + fed.thermo_rows(run)[-1, 2]                   # the last one inserted
    assert 0 < np.sum(later[:, 2] <= max_tag) <= present0
    cycles = (until - end) / (end - start)
    assert len(later) == pytest.approx(cycles * len(recorded), abs=0.1 * cycles * len(recorded))
    # a cycle is longer than any stay: from the second on, each cycle repeats
    # the one before, residence and temperatures, shifted by its length
    length = end - start
    by_cycle = [later[(later[:, 0] > end + c * length) & (later[:, 0] <= end + (c + 1) * length)]
                for c in range(3)]
    assert np.max(recorded[:, 4]) < length * fed.DT
    assert np.array_equal(by_cycle[1][:, 0] - length, by_cycle[0][:, 0])
    assert np.allclose(by_cycle[2][:, 4], by_cycle[1][:, 4], rtol=1e-12)
    assert np.max(np.abs(by_cycle[2][:, 5:] - by_cycle[1][:, 5:])) < 1e-9
    # ...with the residence times the floor had: a particle continues where it
    # is (a wrong assignment would add or cut up to a whole passage, ~0.5 s)
    assert np.mean(later[:, 4]) == pytest.approx(np.mean(recorded[:, 4]), rel=0.1)
    assert later[:, 4].max() < 1.25 * recorded[:, 4].max()
    assert later[:, 4].min() > 0.8 * recorded[:, 4].min()
    rows = ledger_rows(out / "ledger.replay.txt")
    state0 = fed.thermo_rows(run)
    state0 = state0[state0[:, 0] == WINDOW_START][0]
    charged0, gone0 = state0[C_NCHARGED], state0[C_NGONE]
    present = state0[1] + (rows[:, R_NCHARGED] - charged0) - (rows[:, R_NGONE] - gone0)
    assert np.all(present > 0) and np.ptp(present) <= 2 * present0     # steady, never empty
    assert np.max(np.abs(rows[:, R_CLOSURE])) < 1e-9 * np.max(np.abs(rows[:, R_WALL]))
    # --period: the cycle a whole number of periods (a floor's arm back where it was)
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", end + 10 * EVERY, "--out", tmp_path / "periodic", "--period", 7000)
    assert res.returncode == 0, res.stdout + res.stderr
    header = (tmp_path / "periodic" / "ledger.replay.txt").read_text().splitlines()[0]
    a, b = map(int, re.search(r"cycled steps (\d+)\.\.(\d+)", header).groups())
    assert (b - a) % 7000 == 0 and b - a >= 7000
    # --cycle-from: the cycle starts at or after that step
    later_start = (start + end) // 2
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", end + 10 * EVERY, "--out", tmp_path / "late", "--cycle-from",
                 later_start)
    assert res.returncode == 0, res.stdout + res.stderr
    header = (tmp_path / "late" / "ledger.replay.txt").read_text().splitlines()[0]
    assert later_start <= int(re.search(r"cycled steps (\d+)\.\.", header).group(1)) < end
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", end + 10 * EVERY, "--out", tmp_path / "late", "--cycle-from",
                 STEADY_STEPS)
    assert res.returncode == 1 and f"--cycle-from {STEADY_STEPS}: not inside the window" in res.stderr
    # fed from a stream at 330 K: each charged particle brings C (330 K - T0)
    stream = tmp_path / "stream.txt"
    with open(stream, "w") as f:
        for k in range(400):
            f.write(f"{k} 0 {k + 1} 0 0 330 330 {float(coupled[0, 7])!r} {float(coupled[0, 8])!r} 1 {fed.N} "
                    + " ".join(["330"] * fed.N) + "\n")
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", end, "--out", tmp_path / "streamed", "--ledger-every", EVERY,
                 "--feed-stream", stream)
    assert res.returncode == 0, res.stdout + res.stderr
    last = ledger_rows(tmp_path / "streamed" / "ledger.replay.txt")[-1]
    joined = last[R_NCHARGED] - charged0
    assert joined >= 10
    assert last[R_CHARGED] == pytest.approx(
        state0[C_CHARGED] + joined * fed.capacity(coupled[0, 7]) * (330.0 - fed.T0), rel=1e-9)
    # the join log: every particle that joined, once, with the stream's rows in
    # order; each discharged one that joined is in it (the floor-to-floor link)
    joins = np.array([line.split() for line in
                      (tmp_path / "streamed" / "join_log.txt").read_text().splitlines()
                      if not line.startswith("#")], dtype=np.int64)
    assert len(joins) == joined
    assert np.array_equal(joins[:, 2], np.arange(1, len(joins) + 1))
    assert np.all(np.diff(joins[:, 0]) >= 0) and joins[0, 0] > WINDOW_START
    streamed = fed.discharge_log(tmp_path / "streamed" / "discharge_log.txt")
    seen = {(int(t), int(s)) for s, t in joins[:, :2]}
    charged = streamed[streamed[:, 3] > WINDOW_START]
    assert len(charged) >= 3
    assert all((int(r[2]), int(r[3])) in seen for r in charged)
    # charged at the feed temperature: row 0
    plain = np.array([line.split() for line in (out / "join_log.txt").read_text().splitlines()
                      if not line.startswith("#")], dtype=np.int64)
    assert len(plain) > len(joins) and not plain[:, 2].any()


def test_open_replay_errors(tmp_path):
    """A batch option on a fed floor's recording, a feed option on a batch's,
    a stream that runs out, a join log on the discharge log's file: each named."""
    deck = fed.fed_deck(tmp_path, steps=6000,
                        heat_extra=f" record rec 0 6000 record_positions {EVERY}")
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output[-3000:]
    base = ("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
            "--until", 6000, "--out", tmp_path / "r")
    res = replay(*base, "--merge-updates", 4)
    assert res.returncode == 2 and "a fed floor's recording" in res.stderr
    assert "--merge-updates do not apply" in res.stderr
    stream = tmp_path / "short.txt"
    row = "10 0 1 0 0 330 330 0.001 {!r} 1 " + f"{fed.N} " + " ".join(["330"] * fed.N) + "\n"
    stream.write_text(row.format(1.5 * fed.R))
    res = replay(*base, "--feed-stream", stream)
    assert res.returncode == 1 and "particle 1 of" in res.stderr
    assert "has another radius than the particle joining at step" in res.stderr
    stream.write_text(row.format(fed.R))
    res = replay(*base, "--feed-stream", stream)
    assert res.returncode == 1 and "holds 1 particle(s)" in res.stderr
    assert "the stream ran out" in res.stderr, res.stderr
    stream.write_text("10 0 1\n")
    res = replay(*base, "--feed-stream", stream)
    assert res.returncode == 1 and "short.txt:1 is no discharge-log row" in res.stderr
    assert not (tmp_path / "r" / "discharge_log.txt").exists()
    for part in (tmp_path / "r").glob("*.part"):      # of the failed runs above
        part.unlink()
    res = replay(*base, "--join-log", tmp_path / "r" / "discharge_log.txt")
    assert res.returncode == 2 and "names the file of --discharge-log or --feed-stream" in res.stderr
    assert not list((tmp_path / "r").glob("*.part"))          # refused before anything is written

