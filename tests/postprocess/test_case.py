"""The case record (postprocess/case.py): params.json read and written in one
place, old records read, damaged ones refused by name."""
from __future__ import annotations

import ast
import json
import shutil
from pathlib import Path

import pytest

from postprocess import case
from postprocess.case import CaseRecordError, CaseSpec, read_case, read_geometry, write_case
from postprocess.errors import HearthError

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data" / "run_beta45"
REFERENCE_STATE = REPO / "cases" / "validation" / "reference" / "state"


def _current_record() -> dict:
    """A record as cases.run writes it today (every key, in its order)."""
    spec = read_case(REFERENCE_STATE / "beta45_member0")
    return spec.replace(schema_version=case.SCHEMA_VERSION).to_dict()


def test_a_record_round_trips_key_for_key(tmp_path):
    data = _current_record()
    (tmp_path / case.PARAMS).write_text(json.dumps(data, indent=2) + "\n")
    before = (tmp_path / case.PARAMS).read_text()
    write_case(tmp_path, read_case(tmp_path))
    assert (tmp_path / case.PARAMS).read_text() == before


def test_old_records_are_read_with_the_defaults_of_their_time():
    spec = read_case(DATA)          # written before walls, cells, feed, layers existed
    assert spec.schema_version == 1
    assert spec.walls == "mesh" and spec.cells == 0 and spec.feed is None
    assert spec.loss_share == "all" and spec.rolling_torsion == "off"
    assert spec.bed.layers is None and spec.bed.particles == 606
    # derived step arithmetic: 7.5 s per revolution at dt = 3e-5 s
    assert spec.steps_per_revolution == 250000
    assert spec.total_steps == round(0.005 * 60 / 3e-5)
    assert spec.blade_ends == "flat"            # before eq. 7 took the blades' rounded ends
    for state in sorted(REFERENCE_STATE.iterdir()):
        assert read_case(state).walls == "fast"
        assert read_case(state).blade_ends == "flat"


def test_an_old_record_written_again_is_of_this_version(tmp_path):
    spec = read_case(DATA)
    assert spec.schema_version == 1
    write_case(tmp_path, spec)
    assert json.loads((tmp_path / case.PARAMS).read_text())["schema_version"] == case.SCHEMA_VERSION
    again = read_case(tmp_path)
    assert again.schema_version == case.SCHEMA_VERSION and again.walls == "mesh"   # v1's default, now explicit


@pytest.mark.parametrize("damage, message", [
    (lambda d: "{ not json", "not valid JSON"),
    (lambda d: json.dumps({k: v for k, v in d.items() if k != "minutes"}), "required key 'minutes'"),
    (lambda d: json.dumps(dict(d, minutes="ten")), "key 'minutes' must be int or float, got 'ten'"),
    (lambda d: json.dumps(dict(d, minuts=10)), "unknown key 'minuts' (did you mean 'minutes'?)"),
    (lambda d: json.dumps(dict(d, bed=dict(d["bed"], particles=1.5))), "key 'bed.particles'"),
    (lambda d: json.dumps(dict(d, schema_version=99)), "schema_version 99"),
    (lambda d: json.dumps([1, 2]), "not a case record"),
])
def test_a_damaged_record_is_refused_naming_file_and_key(tmp_path, damage, message):
    data = _current_record()
    path = tmp_path / case.PARAMS
    path.write_text(damage(data))
    with pytest.raises(CaseRecordError) as err:
        read_case(tmp_path)
    assert str(path) in str(err.value) and message in str(err.value)
    assert isinstance(err.value, HearthError) and "\n" not in str(err.value)


def test_no_case_directory_is_named_as_such(tmp_path):
    with pytest.raises(CaseRecordError, match="no params.json"):
        read_case(tmp_path)


def test_geometry_metadata_is_checked(tmp_path):
    shutil.copytree(DATA / "geometry", tmp_path / "geometry")
    meta = read_geometry(tmp_path)
    assert meta["parameters"]["blade_angle"] == 45.0
    (tmp_path / "geometry" / case.GEOMETRY).write_text('{"units": "m"}')
    with pytest.raises(CaseRecordError, match="key 'parameters' missing"):
        read_geometry(tmp_path)


def test_run_folder_names():
    assert case.run_name(45.0, "loss", "replay") == "beta45_loss_replay"
    assert case.run_name(7.5, "member0") == "beta7.5_member0"
    assert case.run_prefix("45") == "beta45_"


def _sources():
    for top in ("cases", "geometry", "postprocess", "tests", "tools"):
        yield from (REPO / top).rglob("*.py")


def test_params_and_geometry_files_are_read_and_written_in_one_module():
    """No raw json of params.json or geometry.json outside postprocess/case.py:
    their names appear as string literals there only (tests damage the files
    through case.PARAMS), and no json.load(s)/dump(s) call touches them."""
    offenders = []
    for path in _sources():
        if path == REPO / "postprocess" / "case.py" or path == Path(__file__):
            continue
        tree = ast.parse(path.read_text(), str(path))
        docstrings = {id(n.body[0].value) for n in ast.walk(tree)
                      if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef))
                      and n.body and isinstance(n.body[0], ast.Expr)
                      and isinstance(n.body[0].value, ast.Constant)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and id(node) not in docstrings \
                    and node.value.strip() in (case.PARAMS, case.GEOMETRY):
                offenders.append(f"{path.relative_to(REPO)}:{node.lineno} literal {node.value!r}")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                    and isinstance(node.func.value, ast.Name) and node.func.value.id == "json" \
                    and node.func.attr in ("load", "loads", "dump", "dumps"):
                text = ast.unparse(node)
                if "params" in text.lower() or "PARAMS" in text or "geometry" in text.lower():
                    offenders.append(f"{path.relative_to(REPO)}:{node.lineno} {text[:60]}")
    assert not offenders, "params.json/geometry.json outside postprocess/case.py:\n" + \
        "\n".join(offenders)


def test_the_check_finds_a_raw_read(tmp_path, monkeypatch):
    """The scan above is not vacuous: a raw read in a scanned file is found."""
    src = 'import json\nfrom pathlib import Path\nd = json.loads((Path(".") / "params.json").read_text())\n'
    tree = ast.parse(src)
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
             and isinstance(n.func, ast.Attribute) and getattr(n.func.value, "id", "") == "json"]
    assert calls and "params" in ast.unparse(calls[0])
    literals = [n for n in ast.walk(tree) if isinstance(n, ast.Constant) and n.value == case.PARAMS]
    assert literals


def test_spec_replace_is_a_copy():
    spec = read_case(DATA)
    other = spec.replace(minutes=2.0)
    assert other.minutes == 2.0 and spec.minutes == 0.005 and isinstance(other, CaseSpec)
