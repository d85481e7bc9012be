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
#: The copy of another floor's discharge log a fed case charges from
#: (cases.run --feed-stream), in its directory.
FEED_STREAM = "feed_stream.txt"
#: A replayed fed floor's join log in its directory (hearth-replay --join-log):
#: per joining particle its step, tag and the row of the feed stream it took.
JOIN_LOG = "join_log.txt"
#: The log's columns, in the order fix heat/shells writes them; then radius_m,
#: type, n and the particle's thermal state T_1 ... T_n (shells, core first,
#: then the cells' nodes; logs of older builds end at mass_kg).
COLUMNS = ("step", "time_s", "tag", "step_seen", "residence_s", "T_surface_K", "T_mean_K",
           "mass_kg")
#: Columns after COLUMNS before the state (n: the state's length).
STATE_HEAD = ("radius_m", "type", "n")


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
    #: per particle [m], atom type, and thermal state [K] (n per particle;
    #: NaN, -1 and no columns for a log of an older build)
    radius_m: np.ndarray | None = None
    type: np.ndarray | None = None
    state_K: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = self.tag.size
        if self.radius_m is None:
            self.radius_m = np.full(n, np.nan)
        if self.type is None:
            self.type = np.full(n, -1, dtype=int)
        if self.state_K is None:
            self.state_K = np.zeros((n, 0))

    def __len__(self) -> int:
        return int(self.tag.size)

    def select(self, keep: np.ndarray) -> "DischargeLog":
        return DischargeLog(*(getattr(self, c)[keep] for c in COLUMNS), radius_m=self.radius_m[keep],
                            type=self.type[keep], state_K=self.state_K[keep])


def read_discharge_log(path: str | Path) -> DischargeLog:
    """The rows of ``path`` in the order a feed takes them, (step, tag); a
    particle written twice (a run
    resumed from before its discharge writes it again) counts once, as last
    written. A particle is its tag and the step it joined, as fix
    heat/shells keys it: LIGGGHTS may give a deleted atom's tag to a new one."""
    path = Path(path)
    if not path.is_file():
        raise DischargeLogError(f"{path}: no such discharge log")
    rows, width = [], None
    head = len(COLUMNS) + len(STATE_HEAD)
    for k, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        words = line.split()
        try:
            values = [float(w) for w in words]
        except ValueError:
            raise DischargeLogError(f"{path}:{k}: not a number in {line!r}") from None
        expected = len(COLUMNS)
        if len(values) > len(COLUMNS):
            expected = head + (int(values[head - 1]) if len(values) >= head else 0)
        if len(values) != expected or (width is not None and expected != width):
            raise DischargeLogError(
                f"{path}:{k}: {len(values)} columns, expected {width or expected} "
                f"({', '.join(COLUMNS)}[, {', '.join(STATE_HEAD)}, T_1 ... T_n])")
        width = expected
        rows.append(values)
    data = np.array(rows, dtype=float).reshape(-1, width or len(COLUMNS))
    # the last row of each particle (tag, step joined)
    _, last = np.unique(data[::-1, 2:4], axis=0, return_index=True)
    data = data[np.sort(data.shape[0] - 1 - last)]
    data = data[np.lexsort((data[:, 2], data[:, 0]))]      # (step, tag), as a feed takes them
    cols = [data[:, k] for k in range(len(COLUMNS))]
    cols[2] = cols[2].astype(int)
    if data.shape[1] == len(COLUMNS):
        return DischargeLog(*cols)
    n = len(COLUMNS)
    return DischargeLog(*cols, radius_m=data[:, n], type=data[:, n + 1].astype(int),
                        state_K=data[:, head:])


@dataclass
class JoinLog:
    """A replayed fed floor's joins, one entry per particle: the step it
    joined (the discharge log's step_seen), its tag, and the feed stream's
    row it took (1-based in the stream's order of (step, tag); 0: charged at
    the feed temperature)."""
    step: np.ndarray
    tag: np.ndarray
    stream_row: np.ndarray

    def __len__(self) -> int:
        return int(self.tag.size)


def read_join_log(path: str | Path) -> JoinLog:
    """The rows of a join log (hearth-replay --join-log), in its order."""
    path = Path(path)
    if not path.is_file():
        raise DischargeLogError(f"{path}: no such join log (a fed floor replayed by this build "
                                f"writes one)")
    rows = []
    for k, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        words = line.split()
        try:
            values = [int(w) for w in words]
        except ValueError:
            raise DischargeLogError(f"{path}:{k}: not an integer in {line!r}") from None
        if len(values) != 3 or values[2] < 0:
            raise DischargeLogError(f"{path}:{k}: expected step tag stream_row (>= 0), "
                                    f"got {line!r}")
        rows.append(values)
    data = np.array(rows, dtype=np.int64).reshape(-1, 3)
    return JoinLog(step=data[:, 0], tag=data[:, 1], stream_row=data[:, 2])
