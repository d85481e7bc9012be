"""The Makefile's clean targets: `make clean` removes build/ and the
product's results but keeps the validation campaigns' (hours of runs);
`make clean-validation` removes those.

Each test copies the Makefile and the make files it includes into a temporary
directory, fills a fake results/ tree there and runs the real `make` in it.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="needs GNU make")

# Where the validation campaigns write (cases/validation/validation.mk):
# replay-validation and replay-ensemble, walls-validation, bench, references
# (runs, their replays, the table, the figure), the orientation convergence,
# the packed bed.
VALIDATION = [
    "results/replay_validation/beta45_coupled/summary.json",
    "results/replay_validation/beta45_member10007/summary.json",
    "results/walls/fast_beta45/summary.json",
    "results/walls/walls_comparison.csv",
    "results/bench/ratios.csv",
    "results/reference/beta0_member0/log.liggghts",
    "results/reference_replay/beta0_member0_w4/summary.json",
    "results/reference_validation.csv",
    "results/reference_distributions.png",
    "results/orientation/convergence.csv",
    "results/packed_bed/packed_bed.csv",
    "results/reference_pipeline/case_m2_w12_r1/beta0_member0/summary.json",
    "results/sensitivity/beta45_control/summary.json",
    "results/branching/beta45_loss/decorrelation.csv",
    # the calibrated mechanics' references beside the paper's (issue #30), the spread table
    "results/reference_calibrated/beta45_member0/log.liggghts",
    "results/reference_replay_calibrated/beta45_member0_w4/summary.json",
    "results/reference_pipeline_calibrated/case_m2_w8_r1/beta45_member0/summary.json",
    "results/reference_validation_calibrated.csv",
    "results/spread.csv",
    "results/cells_study/beta45_loss_cells48/summary.json",
]
# What the product's targets write (make case, demo, study, rfsa, continuous,
# multilayer, python -m geometry), and the build.
PRODUCT = [
    "results/beta45_loss/summary.json",
    "results/demo/summary.txt",
    "results/study/beta45_loss/summary.json",
    "results/study/study_table.csv",
    "results/rfsa/beta45/summary.json",
    "results/continuous/beta45_feed5/continuous.csv",
    "results/multilayer/beta45_layers2_all/layers.csv",
    "results/geometry/45/floor.stl",
    "results/reference_like_but_not_validation/x",
    "build/liggghts-hearth",
    "build/CMakeFiles/x.o",
    ".pytest_cache/v/cache/lastfailed",
]


def validation_defaults() -> list[str]:
    """The default output paths under results/ that cases/validation's modules
    name (`REPO / "results" / "walls"`), so a new campaign's folder is kept too."""
    found = set()
    for source in (REPO / "cases" / "validation").glob("*.py"):
        text = source.read_text(encoding="utf-8")
        found.update(re.findall(r'REPO\s*/\s*"results"\s*/\s*"([^"]+)"', text))
    return sorted(f"results/{name}" for name in found)


def copy_makefiles(dest: Path) -> None:
    """The Makefile and every file it includes, at the same relative paths."""
    shutil.copy(REPO / "Makefile", dest / "Makefile")
    text = (REPO / "Makefile").read_text(encoding="utf-8")
    for included in re.findall(r"^-?include\s+(.+)$", text, flags=re.MULTILINE):
        for name in included.split():
            target = dest / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(REPO / name, target)


def make(tree: Path, *args: str) -> subprocess.CompletedProcess:
    # not the jobserver or flags of a make that runs this test (make test)
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    return subprocess.run(["make", "--no-print-directory", *args], cwd=tree, env=env,
                          capture_output=True, text=True, timeout=60)


def fill(tree: Path, paths: list[str]) -> None:
    for rel in paths:
        path = tree / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("x\n")


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    copy_makefiles(tmp_path)
    fill(tmp_path, VALIDATION + PRODUCT)
    for rel in validation_defaults():
        if not (tmp_path / rel).exists():
            fill(tmp_path, [rel + "/x"])
    (tmp_path / "cases" / "__pycache__").mkdir(parents=True)
    return tmp_path


def test_the_validation_defaults_are_the_known_folders():
    """Every default output the validation modules name is one this file knows."""
    known = {"/".join(Path(p).parts[:2]) for p in VALIDATION}
    assert set(validation_defaults()) <= known


def test_clean_keeps_validation_results(tree: Path):
    done = make(tree, "clean")
    assert done.returncode == 0, done.stderr
    kept = [p for p in VALIDATION + validation_defaults() if not (tree / p).exists()]
    assert not kept, f"make clean removed validation results: {kept}"
    left = [p for p in PRODUCT if (tree / p).exists()]
    assert not left, f"make clean left: {left}"
    assert not (tree / "build").exists()
    assert not (tree / "cases" / "__pycache__").exists()
    assert sorted(p.name for p in (tree / "results").iterdir()) == sorted(
        {Path(p).parts[1] for p in VALIDATION + validation_defaults()})


def test_clean_validation_removes_them_and_nothing_else(tree: Path):
    done = make(tree, "clean-validation")
    assert done.returncode == 0, done.stderr
    left = [p for p in VALIDATION + validation_defaults() if (tree / p).exists()]
    assert not left, f"make clean-validation left: {left}"
    gone = [p for p in PRODUCT if not (tree / p).exists()]
    assert not gone, f"make clean-validation removed: {gone}"


def test_clean_then_clean_validation_removes_results(tree: Path):
    assert make(tree, "clean").returncode == 0
    assert make(tree, "clean-validation").returncode == 0
    assert not (tree / "results").exists()
    # and both are quiet no-ops on a clean tree
    assert make(tree, "clean").returncode == 0
    assert make(tree, "clean-validation").returncode == 0


def test_make_test_runs_the_lint():
    """`make test` runs `make lint` (ruff, pyproject.toml) and `make format-check`
    (clang-format, .clang-format) before the tests."""
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    done = subprocess.run(["make", "-n", "--no-print-directory", "test"], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "ruff check" in done.stdout
    assert "clang-format-14 --dry-run --Werror" in done.stdout
    assert "lint format-check test-cpp test-python" in done.stdout


def test_cells_hearth_runs_both_counts_and_resumes_a_started_case(tmp_path: Path):
    """`make cells-hearth`: per angle the coarse and the fine case (the fine one
    with the innermost shell one node), the radial variant of the coarse one,
    the cameras, 192 - 48 (which checks the mechanics) before the table that
    pairs the fine case with that radial variant; a case with a record but no
    summary continues (--resume)."""
    copy_makefiles(tmp_path)
    fill(tmp_path, ["requirements.lock", "results/cells_study/beta45_loss_cells192/params.json"])
    done = make(tmp_path, "-n", "cells-hearth", "CELLS_ANGLES=0 45")
    assert done.returncode == 0, done.stderr
    commands = done.stdout.replace("\\\n", " ").splitlines()      # continuation lines joined
    runs = {re.search(r"--out (\S+)", c).group(1).split("/")[-1]: c
            for c in commands if "-m cases.run " in c}
    assert sorted(runs) == ["beta0_loss_cells192", "beta0_loss_cells48",
                            "beta45_loss_cells192", "beta45_loss_cells48"]
    for name, c in runs.items():
        fine = name.endswith("192")
        assert ("--cells 192" in c and "--cell-shells 9" in c) == fine, c
        assert ("--cells 48" in c and "--cell-shells" not in c) == (not fine), c
        assert ("--resume" in c) == (name == "beta45_loss_cells192"), c
    radial = [c for c in commands if "-m cases.replay --from" in c]
    assert sorted(re.search(r"--from (\S+)", c).group(1).split("/")[-1] for c in radial) == [
        "beta0_loss_cells48", "beta45_loss_cells48"]
    assert all("--radial" in c and re.search(r"--out \S+_cells48_radial", c) for c in radial)
    assert sum("-m postprocess thermogram" in c for c in commands) == 4
    table = next(k for k, c in enumerate(commands) if "cells_hearth table" in c)
    resolution = next(k for k, c in enumerate(commands) if "cells_hearth resolution" in c)
    assert resolution < table
    cells = re.search(r"--cells (.*?) --radial", commands[table]).group(1).split()
    radials = re.search(r"--radial (.*?) --out", commands[table]).group(1).split()
    assert [p.split("/")[-1] for p in cells] == ["beta0_loss_cells48", "beta0_loss_cells192",
                                                 "beta45_loss_cells48", "beta45_loss_cells192"]
    assert [p.split("/")[-1] for p in radials] == ["beta0_loss_cells48_radial"] * 2 + [
        "beta45_loss_cells48_radial"] * 2
    assert not any("--every" in c for c in runs.values())        # the cells' own default
    pinned = make(tmp_path, "-n", "cells-hearth", "CELLS_ANGLES=0", "CELLS_EVERY=100")
    assert pinned.returncode == 0, pinned.stderr
    pinned_runs = [c for c in pinned.stdout.replace("\\\n", " ").splitlines() if "-m cases.run " in c]
    assert len(pinned_runs) == 2 and all("--every 100 " in c for c in pinned_runs), pinned_runs
