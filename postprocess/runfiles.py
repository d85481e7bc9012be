"""The files of a run directory by time step: dumps, restart files, contact
recordings.  Its records (params.json, geometry/geometry.json) are read by
postprocess.case."""
from __future__ import annotations

from pathlib import Path


def file_step(f: Path) -> int:
    """The time step in a file name ``<stem>.<step>.<ext>`` (dumps, restart
    files, contact recordings)."""
    return int(f.name.split(".")[1])


def dump_files(out: Path, stem: str = "particles") -> list[Path]:
    """Per-frame dump files ``dump/<stem>.<step>.txt`` of a run, in time order."""
    return sorted((Path(out) / "dump").glob(f"{stem}.*.txt"), key=file_step)
