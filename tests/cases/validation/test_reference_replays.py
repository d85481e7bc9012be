"""Replays of a reference record the reference's own trajectory."""
from __future__ import annotations

import csv

import pytest

from cases.casedir import CaseError
from cases.validation import reference, reference_data, reference_replays
from tests.cases.validation.test_reference import TINY

#: A "revolution" of 1000 steps, so that windows of 2, 4 and 8 fit a tiny run.
STEPS_PER_REVOLUTION = 1000


def test_windows_are_cut_from_the_reference_itself(places, monkeypatch):
    """As in the real runs (segments of 8 revolutions from 1 min), the windows
    lie within one segment of the reference: a restart in between would
    perturb the reference's trajectory at round-off, which the chaotic bed
    carries to 0.002 K within 4000 steps."""
    a = places("replays")
    monkeypatch.setattr(reference_data, "WINDOW_START_MINUTES", 0.004)      # step 8000
    monkeypatch.setattr(reference_replays, "revolution_steps",
                        lambda spec: STEPS_PER_REVOLUTION)
    args = [*TINY, "--segment-minutes", "0.004", "--minutes", "0.01"]       # 8000-step segments
    assert reference.main(["run", *args]) == 0                              # to step 20000
    assert (a / "data" / "state" / "beta45_member0" / reference_data.WINDOW_START_RESTART).exists()
    checks = reference_replays.make(45, 0, 0.01)
    assert [w for w, _, _ in checks] == [2, 4, 8]
    for w, shared, diff in checks:
        # the recording run's dumps after the window start: w of them, as the reference's
        assert shared == w
        assert diff == 0.0
    names = reference_replays.collect(45, 0)
    assert sorted(names) == sorted(f"{x}_w{w}" for w in (2, 4, 8)
                                   for x in ("spread", "matched", "stitched", "own", "mixed"))
    with open(a / "data" / "replay" / "beta45_member0_spread_w4.temperatures.csv") as f:
        steps = [int(r[1]) for r in list(csv.reader(f))[1:]]
    assert steps == list(range(13000, 20001, 1000))         # after the window's end
    # a reference that never reached the window start is named
    with pytest.raises(CaseError, match="no restart at"):
        monkeypatch.setattr(reference_data, "WINDOW_START_MINUTES", 0.05)
        reference_replays.make(45, 0, 0.01)


@pytest.mark.parametrize("version,reused", [(b"3", True), (b"4", True), (b"5", True), (b"2", False)])
def test_a_recorded_window_is_reused_if_this_build_reads_it(tmp_path, monkeypatch, version, reused):
    """Windows of formats 3-5 (what hearth-replay reads) are kept; an older one
    is recorded again."""
    monkeypatch.setattr(reference_replays, "ROOT", tmp_path / "reference")
    rec = reference_replays.base_dir(45, 0) / "window8"
    window = rec / reference_replays.WINDOW_PREFIX
    window.parent.mkdir(parents=True)
    window.with_suffix(".end.state").write_bytes(b"")
    window.with_suffix(".contacts").write_bytes(b"HEARTH-CONTACTS" + version + b"\0" * 8)
    monkeypatch.setattr(reference_replays, "record_window", lambda *a: "recorded again")
    assert reference_replays.recording(45, 0, 8) == (rec if reused else "recorded again")
