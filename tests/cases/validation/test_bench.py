"""cases.validation.bench's command line: --variants picks the timed
variants and names an unknown one (no LIGGGHTS run: the check precedes the
case's preparation)."""
import pytest

from cases.validation import bench


def test_unknown_variant_is_named_with_the_known_ones(capsys, tmp_path):
    with pytest.raises(SystemExit) as exc:
        bench.main(["--variants", "mechanics,heat_shells_cells64", "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--variants: unknown variant(s) heat_shells_cells64" in err
    assert "heat_shells_cells48" in err  # the known ones listed
    assert not any(tmp_path.iterdir())  # nothing prepared


def test_every_ratio_names_known_variants():
    names = {v[0] for v in bench.VARIANTS + bench.EXPLORE}
    for label, num, den in bench.RATIOS + bench.EXPLORE_RATIOS:
        assert num in names and den in names, label


def test_negative_untimed_seconds_are_refused(capsys, tmp_path):
    with pytest.raises(SystemExit) as exc:
        bench.main(["--untimed-seconds", "-1", "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert "--untimed-seconds must be >= 0 s, got -1" in capsys.readouterr().err


def test_the_untimed_heating_runs_apart_and_only_the_rest_is_timed(tmp_path):
    """A real (short) bench of the mechanics: 0.03 s of heating untimed, then
    0.015 s timed; the deck's log holds the settling, the untimed run and the
    timed one, and bench.csv the timed steps alone."""
    import csv
    import re
    assert bench.main(["--seconds", "0.015", "--untimed-seconds", "0.03", "--variants", "mechanics",
                       "--repetitions", "1", "--no-industrial", "--no-fed",
                       "--out", str(tmp_path)]) == 0
    loops = [int(n) for n in re.findall(r"Loop time of \S+ on \d+ procs for (\d+) steps",
                                        (tmp_path / "case" / "log.liggghts").read_text())]
    assert loops[-2:] == [1000, 500]             # dt = 3e-5 s
    with open(tmp_path / "bench.csv") as fh:
        (row,) = list(csv.DictReader(fh))
    assert int(row["steps"]) == 500
    assert 0 < float(row["pair_seconds"]) < float(row["loop_seconds"])   # LIGGGHTS' own section


def test_pair_time_ratios_only_between_variants_of_the_same_pair_work():
    work = {v[0]: bench.pair_work_of(v) for v in bench.VARIANTS + bench.EXPLORE}
    assert work["heat_shells_cells48"] == work["mechanics"] == work["mechanics_mesh_walls"]
    assert work["heat_shells_near"] != work["heat_shells"]            # wider neighbour lists
    assert work["heat_shells_skin_2mm"] != work["heat_shells"]
    assert work["heat_shells_2ranks"] != work["heat_shells"]
