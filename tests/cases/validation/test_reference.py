"""The coupled references resume on a new machine from what is committed."""
from __future__ import annotations

import csv
import shutil

from cases.validation import reference

TINY = ["--angle", "45", "--member", "0", "--segment-minutes", "0.002",
        "--dump-seconds", "0.03", "--restart-seconds", "0.06"]


def rows(path):
    with open(path) as f:
        return list(csv.reader(f))


def test_reference_resumes_from_committed_state(places):
    # straight through, in segments of 4000 steps
    a = places("straight")
    assert reference.main(["run", *TINY, "--minutes", "0.006"]) == 0
    straight = rows(a / "data" / "beta45_member0.temperatures.csv")
    # the same, but results/ is lost after 0.004 min: only data/ (committed) remains
    b = places("moved")
    assert reference.main(["run", *TINY, "--minutes", "0.004"]) == 0
    assert (b / "data" / "state" / "beta45_member0" / "restart.gz").exists()
    shutil.rmtree(b / "results")
    assert reference.main(["run", *TINY, "--minutes", "0.006"]) == 0
    moved = rows(b / "data" / "beta45_member0.temperatures.csv")
    assert moved[0] == reference.TEMPERATURE_COLUMNS
    steps = [int(r[1]) for r in moved[1:]]
    assert steps == list(range(0, 12001, 1000))       # nothing lost, nothing twice
    assert moved == straight                          # the restart continues exactly
    hist = rows(b / "data" / "beta45_member0.histogram.csv")
    assert all(sum(map(int, r[2:])) == 606 for r in hist[1:])


def test_calibrated_references_run_beside_the_papers(places):
    """--mechanics calibrated: its own run and committed directories, the
    variant's change in the record and in the deck's materials."""
    from cases import parameters as p
    from postprocess.case import read_case
    a = places("calibrated")
    # two segments: the second resumes the first with the variant again
    assert reference.main(["run", *TINY, "--minutes", "0.004", "--mechanics", "calibrated"]) == 0
    assert not (a / "data").exists() and not (a / "results").exists()
    steps = [int(r[1]) for r in rows(a / "data_calibrated" / "beta45_member0.temperatures.csv")[1:]]
    assert steps == list(range(0, 8001, 1000))
    record = read_case(a / "data_calibrated" / "state" / "beta45_member0")
    assert record.mechanics == "calibrated"
    assert record.contact_overrides == list(p.MECHANICS["calibrated"])
    materials = (a / "results_calibrated" / "beta45_member0" / "materials.in").read_text()
    friction = [line for line in materials.splitlines() if "coefficientFriction" in line][0]
    assert friction.split()[-16] == f"{p.CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION:g}"
