"""The committed form of a run's temperature statistics: the
references (reference.py) and their replays (reference_replays.py) write it,
the comparison (reference_tables.py) reads it.

- ``<name>.temperatures.csv``: per dump the mean, σ, min, max and
  5/25/50/75/95th percentiles of the surface temperature [K];
- ``<name>.histogram.csv``: per dump, counts in BIN_WIDTH bins.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.casedir import REPO, CaseError
from postprocess.case import run_name
from postprocess.dumps import read_dump
from postprocess.runfiles import dump_files
from postprocess.temperatures import surface_temperature

DATA = REPO / "cases" / "validation" / "reference"
#: Where the references run (not committed).
ROOT = REPO / "results" / "reference"
#: The mechanics of the references (cases/parameters.py MECHANICS): the
#: paper's Table A1 in DATA and ROOT, every other variant beside them in
#: ``reference_<variant>`` (issue #30's calibrated references).
PAPER_MECHANICS = "paper"
#: Output interval of the references [s]: the issue asks for 0.5 min or finer.
DUMP_SECONDS = 30.0
#: The replays cut from a reference (reference_replays.py) start their
#: windows at its first restart, after 8 revolutions (1 min): the replay's
#: default coupled phase until issue #29 (past the contact statistics'
#: steady state at revolution 2-5); that restart is kept in the committed
#: state as WINDOW_START_RESTART.  Settings with other warm-ups are judged
#: through the whole pipeline instead (reference_pipeline.py).
WINDOW_START_REVOLUTIONS = 8
WINDOW_START_MINUTES = WINDOW_START_REVOLUTIONS * p.ROTATION_PERIOD / 60.0
WINDOW_START_RESTART = "window_start.restart.gz"
#: The references' blades: flat at their rounded ends in eq. 7, as every
#: member was run before cases.run --blade-ends (issue #28); new members and
#: the pipeline's cases keep it, so an ensemble is one model.
BLADE_ENDS = "flat"
#: Histogram bins of the surface temperature [K]: 0.1 K keeps the binning's
#: share of a Wasserstein distance below 0.05 K (it compares bin centres).
BIN_WIDTH, BIN_LOW, BIN_HIGH = 0.1, 298.0, 344.0
PERCENTILES = (5, 25, 50, 75, 95)


def bin_edges() -> np.ndarray:
    """Edges of the histogram bins [K] (linspace: no rounding drift)."""
    return np.linspace(BIN_LOW, BIN_HIGH, round((BIN_HIGH - BIN_LOW) / BIN_WIDTH) + 1)


HISTOGRAM_COLUMNS = ["t_min", "step", *(f"{e:.2f}" for e in bin_edges()[:-1])]
TEMPERATURE_COLUMNS = ["t_min", "step", "mean_K", "sigma_K", "min_K", "max_K",
                       *(f"p{q}_K" for q in PERCENTILES)]


def name(angle: float, member: int) -> str:
    return run_name(angle, f"member{member}")


def data_dir(mechanics: str = PAPER_MECHANICS) -> Path:
    """The committed statistics and states of the references of ``mechanics``."""
    check_mechanics(mechanics)
    return DATA if mechanics == PAPER_MECHANICS else DATA.with_name(f"{DATA.name}_{mechanics}")


def root_dir(mechanics: str = PAPER_MECHANICS) -> Path:
    """Where the references of ``mechanics`` run (not committed)."""
    check_mechanics(mechanics)
    return ROOT if mechanics == PAPER_MECHANICS else ROOT.with_name(f"{ROOT.name}_{mechanics}")


def check_mechanics(mechanics: str) -> None:
    if mechanics not in p.MECHANICS:
        raise CaseError(f"--mechanics must be one of {', '.join(p.MECHANICS)}, got '{mechanics}'")


def run_dir(angle: float, member: int, mechanics: str = PAPER_MECHANICS) -> Path:
    return root_dir(mechanics) / name(angle, member)


def state_dir(angle: float, member: int, mechanics: str = PAPER_MECHANICS) -> Path:
    """The committed state of a reference: what resuming and replaying need."""
    return data_dir(mechanics) / "state" / name(angle, member)


def merge_csv(path: Path, header: list[str], rows: list[list], key: int = 0) -> None:
    """Write rows into a CSV, keeping committed rows whose key is not among them."""
    old = []
    if path.exists():
        with open(path) as f:
            reader = csv.reader(f)
            found = next(reader, None)
            if found is not None and found != header:
                raise CaseError(f"{path}: columns {found[:4]}... ({len(found)}) differ from "
                                f"{header[:4]}... ({len(header)}) written now; its rows would be "
                                f"lost (collect again from the run's dumps after moving it away)")
            old = [r for r in reader]
    new_keys = {round(float(r[key]), 6) for r in rows}
    kept = [r for r in old if round(float(r[key]), 6) not in new_keys]
    merged = kept + [[f"{v:.6f}" if isinstance(v, float) else v for v in r] for r in rows]
    merged.sort(key=lambda r: float(r[key]))
    tmp = path.with_suffix(".part")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(merged)
    tmp.replace(path)


def temperature_rows(out: Path) -> tuple[list[list], list[list]]:
    """Statistics and histogram rows of every particle dump of a run."""
    edges = bin_edges()
    stats, hist = [], []
    for f in dump_files(out):
        frame = read_dump(f)[0]
        T = surface_temperature(frame)
        t = frame.timestep * p.TIME_STEP / 60.0
        stats.append([round(t, 6), frame.timestep, float(T.mean()), float(T.std()),
                      float(T.min()), float(T.max()),
                      *(float(v) for v in np.percentile(T, PERCENTILES))])
        counts, _ = np.histogram(np.clip(T, BIN_LOW, BIN_HIGH - 1e-9), edges)
        hist.append([round(t, 6), frame.timestep, *map(int, counts)])
    return stats, hist


