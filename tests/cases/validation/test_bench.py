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
