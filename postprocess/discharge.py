"""Reading a fed floor's discharge log (fix heat/shells ``discharge_log``, a
floor charged at the rim and discharged at the shaft): one row per particle,
when its centre first fell below the discharge height, with its residence
time and temperatures."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.errors import HearthError

#: A fed case's discharge log in its directory (cases/casedir.py passes it).
DISCHARGE_LOG = "discharged.txt"
#: The log's columns, in the order fix heat/shells writes them.
COLUMNS = ("step", "time_s", "tag", "step_seen", "residence_s", "T_surface_K", "T_mean_K",
           "mass_kg")


class DischargeLogError(HearthError, ValueError):
    """A discharge log that cannot be read (names the file and the row)."""


@dataclass
class DischargeLog:
    """Columns of a discharge log [SI units], one entry per particle."""
    step: np.ndarray
    time_s: np.ndarray
    tag: np.ndarray
    step_seen: np.ndarray
    residence_s: np.ndarray
    T_surface_K: np.ndarray
    T_mean_K: np.ndarray
    mass_kg: np.ndarray

    def __len__(self) -> int:
        return int(self.tag.size)

    def select(self, keep: np.ndarray) -> "DischargeLog":
        return DischargeLog(*(getattr(self, c)[keep] for c in COLUMNS))


def read_discharge_log(path: str | Path) -> DischargeLog:
    """The rows of ``path`` in time order; a particle written twice (a run
    resumed from before its discharge writes it again) counts once, as last
    written."""
    path = Path(path)
    if not path.is_file():
        raise DischargeLogError(f"{path}: no such discharge log")
    rows = []
    for k, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        words = line.split()
        if len(words) != len(COLUMNS):
            raise DischargeLogError(f"{path}:{k}: {len(words)} columns, expected "
                                    f"{len(COLUMNS)} ({', '.join(COLUMNS)})")
        try:
            rows.append([float(w) for w in words])
        except ValueError:
            raise DischargeLogError(f"{path}:{k}: not a number in {line!r}") from None
    data = np.array(rows, dtype=float).reshape(-1, len(COLUMNS))
    _, last = np.unique(data[::-1, 2], return_index=True)      # the last row of each tag
    data = data[np.sort(data.shape[0] - 1 - last)]
    data = data[np.argsort(data[:, 0], kind="stable")]
    cols = [data[:, k] for k in range(len(COLUMNS))]
    cols[2] = cols[2].astype(int)
    return DischargeLog(*cols)
