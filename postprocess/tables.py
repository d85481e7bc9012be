"""CSV tables: reading named numeric columns, writing a header and rows."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from postprocess.errors import HearthError


class TableFormatError(HearthError, ValueError):
    """A table file lacks a column or a value."""


def read_table(path: str | Path, columns: list[str]) -> dict[str, np.ndarray]:
    """The named numeric columns of a CSV file (lines starting with # skipped)."""
    path = Path(path)
    if not path.is_file():
        raise TableFormatError(f"{path}: no such file")
    with open(path) as fh:
        reader = csv.DictReader(line for line in fh if not line.startswith("#"))
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise TableFormatError(f"{path}: missing column(s) {', '.join(missing)} "
                                   f"(has {', '.join(reader.fieldnames or [])})")
        rows = list(reader)
    out = {}
    for c in columns:
        try:
            out[c] = np.array([float(r[c]) for r in rows])
        except (TypeError, ValueError):
            bad = next(r[c] for r in rows if not _is_number(r[c]))
            raise TableFormatError(f"{path}: column {c}: non-numeric value {bad!r}") from None
    return out


def read_layout_columns(path: Path, columns: list[str], eras=((),),
                        error: type[Exception] = TableFormatError,
                        empty: str | None = None) -> dict[str, np.ndarray]:
    """The columns of a whitespace table written in one of several layouts
    (lines starting with # skipped): ``columns`` now, each of ``eras`` the
    columns a file of an earlier layout lacks, read as 0.  A row of another
    length raises ``error``, naming the expected count of ``columns``; with
    ``empty``, so does a file without rows (that message after the path)."""
    rows = [line.split() for line in path.read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    if empty and not rows:
        raise error(f"{path}: {empty}")
    names, missing = list(columns), ()
    for lacks in eras:
        if rows and all(len(r) == len(columns) - len(lacks) for r in rows):
            names, missing = [c for c in columns if c not in lacks], lacks
            break
    bad = [k for k, r in enumerate(rows) if len(r) != len(names)]
    if bad:
        raise error(f"{path}: row {bad[0] + 1} has {len(rows[bad[0]])} columns, "
                    f"expected {len(names)}")
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    out = {name: data[:, k] for k, name in enumerate(names)}
    for c in missing:
        out[c] = np.zeros(len(rows))
    return out


def _is_number(text) -> bool:
    try:
        float(text)
    except (TypeError, ValueError):
        return False
    return True


def write_csv(path: Path, header: list[str], rows) -> Path:
    """``header`` and ``rows`` to ``path`` (its folder made if missing)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def differences(reference: dict, runs, values_of, times, quantities, digits: int = 2):
    """Each run's ``values_of(run, times)`` minus ``reference``'s, quantity by
    quantity: CSV rows (run name, time, one difference per quantity) and one
    markdown row per run ('a / b / ...' over the times, '–' for nan)."""
    import math
    rows, lines = [], []
    for run in runs:
        v = values_of(run, times)
        d = {q: [a - b for a, b in zip(v[q], reference[q])] for q in quantities}
        rows += [[Path(run).name, w, *(d[q][k] for q in quantities)] for k, w in enumerate(times)]
        lines.append(f"| {Path(run).name} | " + " | ".join(
            " / ".join("–" if math.isnan(x) else f"{x:+.{digits}f}" for x in d[q])
            for q in quantities) + " |")
    return rows, lines
