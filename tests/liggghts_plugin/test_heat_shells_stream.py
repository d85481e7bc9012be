"""A stream between floors (issue #32): one floor's discharge log, with each
particle's whole thermal state, is the feed of the next (fix heat/shells ...
feed_stream FILE).

Floor 1 is the fed plate of test_heat_shells_feed (14 particles through);
floor 2 the same plate, its 12 charged particles taking floor 1's first 12
discharged states in the order floor 1 discharged them.  Heat contents are
computed here from the logged states and the dumps."""
from __future__ import annotations

import numpy as np
import pytest

from postprocess.discharge import read_discharge_log
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd
from tests.liggghts_plugin.test_heat_shells_feed import (
    DT,
    INSERTED,
    N0,
    STEPS,
    T0,
    T_FEED,
    N,
    capacity,
    fed_deck,
    fixes,
    shell_fractions,
    shells,
    thermo_rows,
)


def content(mass: np.ndarray, state: np.ndarray) -> np.ndarray:
    """Heat content over T0 [J] of radial particles from their shell temperatures."""
    return capacity(mass) * np.sum(shell_fractions() * (state[:, :N] - T0), axis=1)


@pytest.fixture(scope="module")
def floor_1(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("floor1")
    run = run_deck(fed_deck(tmp), tmp)
    assert run.returncode == 0, run.output[-3000:]
    return tmp, thermo_rows(run), read_discharge_log(tmp / "discharged.txt")


def first_dumps(run_dir) -> dict[int, tuple[float, float, np.ndarray]]:
    """Per charged particle (tag > N0) at its first dump: the step it was
    first seen, its mass, its shells."""
    out = {}
    for path in sorted(run_dir.glob("feed.*.dump"), key=lambda f: int(f.name.split(".")[1])):
        f = read_dump(path)[0].sorted_by_id()
        for k, tag in enumerate(f["id"]):
            if tag > N0 and tag not in out:
                out[int(tag)] = (float(f["f_heat_feed[1]"][k]), float(f["mass"][k]), shells(f)[k])
    return out


def test_the_discharge_log_holds_each_state(floor_1):
    _, rows, log = floor_1
    assert len(log) == N0 + INSERTED
    assert log.state_K.shape == (len(log), N)                      # radial: the shells
    assert np.all(log.radius_m == pytest.approx(hd.PARTICLE_RADIUS, rel=1e-15))
    assert np.all(log.type == 1)
    # the mean temperature column is the state's volume mean
    means = np.sum(shell_fractions() * log.state_K, axis=1)
    assert means == pytest.approx(log.T_mean_K, rel=0, abs=1e-10)
    assert log.state_K[:, -1] == pytest.approx(log.T_surface_K, rel=1e-14)   # %.15g there
    # floor 1's heat gone: the logged contents, to round-off
    assert rows[-1][8] == pytest.approx(np.sum(content(log.mass_kg, log.state_K)), rel=1e-12)


def test_a_particle_leaving_floor_1_enters_floor_2_with_its_state(floor_1, tmp_path):
    """Each charged particle of floor 2 carries, at its first dump (still
    falling: no contact, only conduction inside), the heat content of the
    state floor 1 logged for it, rows taken in floor 1's order, joiners of
    one update in tag order; the charged heat of floor 2 is floor 1's gone
    heat of those particles, so the two floors' ledgers close together."""
    _, rows_1, log = floor_1
    feed = f"feed_stream {floor_1[0] / 'discharged.txt'} join_log joins.txt"
    run = run_deck(fed_deck(tmp_path, feed=feed), tmp_path)
    assert run.returncode == 0, run.output[-3000:]
    rows_2 = thermo_rows(run)
    first = first_dumps(tmp_path)
    assert len(first) == INSERTED
    order = sorted(first, key=lambda tag: (first[tag][0], tag))
    expected = content(log.mass_kg[:INSERTED], log.state_K[:INSERTED])
    got = content(np.array([first[t][1] for t in order]), np.array([first[t][2] for t in order]))
    assert got == pytest.approx(expected, rel=1e-12)
    # the join log names, per particle, the stream row it took: its very state
    from postprocess.discharge import read_join_log
    joins = read_join_log(tmp_path / "joins.txt")
    assert sorted(joins.tag) == sorted(first) and list(joins.stream_row) == list(
        range(1, INSERTED + 1))
    for step, tag, row in zip(joins.step, joins.tag, joins.stream_row):
        assert first[int(tag)][0] == step                         # f_heat_feed[1]: step seen
        assert content(np.array([first[int(tag)][1]]), first[int(tag)][2][None, :])[0] == \
            pytest.approx(expected[row - 1], rel=1e-12)
    # the states differ (the floor's history), so the order is tested
    assert np.ptp(expected) > 1e-3 * np.abs(expected).max()
    charged_2, gone_1 = rows_2[-1][7], rows_1[-1][8]
    assert charged_2 == pytest.approx(np.sum(expected), rel=1e-12)
    # the furnace's ledger: floor 1's gone = floor 2's charged + the two left in the log
    untaken = np.sum(content(log.mass_kg[INSERTED:], log.state_K[INSERTED:]))
    assert gone_1 - untaken - charged_2 == pytest.approx(0.0, abs=1e-12 * abs(gone_1))
    for rows in (rows_1, rows_2):
        assert abs(rows[-1][6]) < 1e-9 * max(abs(rows[-1][4]), 1e-12)   # each floor closes


def test_the_stream_on_two_ranks_and_across_a_restart(floor_1, tmp_path):
    """The same assignment of states on 2 ranks, and when floor 2 stops
    half-way and continues from its restart (the stream's position in it)."""
    feed = f"feed_stream {floor_1[0] / 'discharged.txt'} join_log joins.txt"
    one = run_deck(fed_deck(tmp_path / "one", feed=feed), tmp_path / "one")
    two = run_deck(fed_deck(tmp_path / "two", feed=feed), tmp_path / "two", nprocs=2)
    assert one.returncode == 0 and two.returncode == 0, (one.output + two.output)[-3000:]
    a, b = first_dumps(tmp_path / "one"), first_dumps(tmp_path / "two")
    assert sorted(a) == sorted(b)
    for tag in a:
        assert b[tag][2] == pytest.approx(a[tag][2], rel=0, abs=1e-9), tag
    half = STEPS // 2
    d = tmp_path / "restarted"
    first = run_deck(fed_deck(d, restart_at=half, feed=feed), d)
    assert first.returncode == 0, first.output[-3000:]
    second = run_deck(hd.restart_header("fed.restart", DT, 1.0, 1e-4) + f"""
fix Temp all property/atom Temp scalar yes yes no {T0}
fix heatFlux all property/atom heatFlux scalar no no no 0
""" + fixes(feed=feed) + f"run {STEPS - half}\n", d)
    assert second.returncode == 0, second.output[-3000:]
    ref, cont = thermo_rows(one), thermo_rows(second)
    assert cont[-1][9] == ref[-1][9] == INSERTED
    assert cont[-1][7] == pytest.approx(ref[-1][7], rel=1e-9)           # the same states charged
    c = first_dumps(d)
    for tag in a:
        assert c[tag][2] == pytest.approx(a[tag][2], rel=0, abs=1e-6), tag
    # the join log: the same on 2 ranks and across the restart (its rows
    # after the restart's step written once)
    joins = (tmp_path / "one" / "joins.txt").read_text()
    assert len(joins.splitlines()) == 2 + INSERTED
    assert (tmp_path / "two" / "joins.txt").read_text() == joins
    assert (d / "joins.txt").read_text() == joins


def test_rows_of_one_step_are_taken_in_tag_order(floor_1, tmp_path):
    """Two particles discharged at one update are written rank by rank; the
    stream takes them by (step, tag), so a floor run on N ranks feeds the
    next as on one: floor 1's log with its rows reversed feeds the same."""
    lines = (floor_1[0] / "discharged.txt").read_text().splitlines()
    header, rows = lines[:2], lines[2:]
    reversed_log = tmp_path / "reversed.txt"
    reversed_log.write_text("\n".join(header + rows[::-1]) + "\n")
    a = run_deck(fed_deck(tmp_path / "a", feed=f"feed_stream {floor_1[0] / 'discharged.txt'}"),
                 tmp_path / "a")
    b = run_deck(fed_deck(tmp_path / "b", feed=f"feed_stream {reversed_log}"), tmp_path / "b")
    assert a.returncode == 0 and b.returncode == 0, (a.output + b.output)[-3000:]
    assert thermo_rows(a)[-1][7] == thermo_rows(b)[-1][7]


def test_stream_errors(floor_1, tmp_path):
    """Both feeds named; the join log on the stream's file; a stream
    shorter than the feed (named, with the counts); a log of an older build without states; a stream of another
    model's state size."""
    log_path = floor_1[0] / "discharged.txt"
    both = run_deck(fed_deck(tmp_path / "both", feed=f"feed_temperature {T_FEED} feed_stream "
                             f"{log_path}", steps=10), tmp_path / "both")
    assert both.returncode != 0 and "'feed_temperature' and 'feed_stream' both" in both.output
    joined = run_deck(fed_deck(tmp_path / "joined", feed=f"feed_stream {log_path} join_log "
                               f"{log_path}", steps=10), tmp_path / "joined")
    assert joined.returncode != 0
    assert "'join_log' names the file of 'feed_stream' or 'discharge_log'" in joined.output
    itself = run_deck(fed_deck(tmp_path / "self", feed="feed_stream discharged.txt", steps=10),
                      tmp_path / "self")
    assert itself.returncode != 0
    assert "'feed_stream' and 'discharge_log' name the same file" in itself.output
    lines = log_path.read_text().splitlines()
    short = tmp_path / "short.txt"
    short.write_text("\n".join(lines[:2 + 5]) + "\n")             # 2 header lines, 5 particles
    run = run_deck(fed_deck(tmp_path / "short", feed=f"feed_stream {short}"), tmp_path / "short")
    assert run.returncode != 0
    assert f"'{short}' holds 5 particle(s)" in run.output and "the stream ran out" in run.output
    old = tmp_path / "old.txt"
    old.write_text("\n".join(lines[:2] + [" ".join(r.split()[:8]) for r in lines[2:]]) + "\n")
    run = run_deck(fed_deck(tmp_path / "old", feed=f"feed_stream {old}", steps=10), tmp_path / "old")
    assert run.returncode != 0 and f"{old}:3 is no discharge-log row with a thermal state" in run.output
    run = run_deck(fed_deck(tmp_path / "cells", feed=f"feed_stream {log_path}",
                            heat_extra=" cells 4 cell_shells 2"), tmp_path / "cells")
    assert run.returncode != 0
    assert "has a thermal state of another size (shells, cells)" in run.output
    # the radial stream: N shells; the cells: N shells and (N - 2) + 2 x 4 nodes
    assert f"{N} values) has" in run.output and f"{N + (N - 2) + 2 * 4} values)" in run.output


def test_the_stream_carries_the_cells(tmp_path):
    """Orientation-resolved particles (cells 4 in the outer 2 shells): the
    logged state is the shells and every node; floor 2's charged heat is the
    content of the nodes it took (inner shells whole, each cell a quarter of
    its shell)."""
    cells, cs = 4, 2
    extra = f" cells {cells} cell_shells {cs}"
    one = tmp_path / "floor1"
    run = run_deck(fed_deck(one, heat_extra=extra), one)
    assert run.returncode == 0, run.output[-3000:]
    log = read_discharge_log(one / "discharged.txt")
    nodes = (N - cs) + cs * cells
    assert log.state_K.shape == (N0 + INSERTED, N + nodes)
    two = tmp_path / "floor2"
    run = run_deck(fed_deck(two, heat_extra=extra, feed=f"feed_stream {one / 'discharged.txt'}"), two)
    assert run.returncode == 0, run.output[-3000:]
    node_T = log.state_K[:INSERTED, N:]
    frac = shell_fractions()
    weights = np.concatenate([frac[:N - cs], np.repeat(frac[N - cs:] / cells, cells)])
    expected = np.sum(capacity(log.mass_kg[:INSERTED]) * np.sum(weights * (node_T - T0), axis=1))
    assert thermo_rows(run)[-1][7] == pytest.approx(expected, rel=1e-12)
    # the particles differ (a wrong node, or none taken, would change the sum);
    # at this capacity factor each is uniform inside by the time it is logged
    assert np.ptp(node_T.mean(axis=1)) > 1e-3
