"""Reading LIGGGHTS text dumps (``dump custom``) into numpy arrays."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from postprocess.errors import HearthError


class DumpFormatError(HearthError, ValueError):
    """A dump file is missing, truncated or lacks a required column."""


@dataclass
class DumpFrame:
    """One snapshot: the time step, box bounds and per-atom columns."""
    timestep: int
    box: np.ndarray                      # (3, 2) [m]
    columns: dict[str, np.ndarray] = field(default_factory=dict)
    path: Path | None = None             # the file it was read from, for messages

    @property
    def where(self) -> str:
        """The frame in an error message: its file and step."""
        return (f"{self.path} (step {self.timestep})" if self.path is not None
                else f"dump at step {self.timestep}")

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise DumpFormatError(f"{self.where}: column '{name}' not in dump "
                                  f"(has: {', '.join(self.columns)})") from None

    @property
    def natoms(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def sorted_by_id(self) -> "DumpFrame":
        order = np.argsort(self["id"])
        return DumpFrame(self.timestep, self.box,
                         {k: v[order] for k, v in self.columns.items()}, self.path)


def read_dump(path: str | Path) -> list[DumpFrame]:
    """Read every frame of a ``dump custom`` text file.

    Raises
    ------
    DumpFormatError
        If the file is missing, empty or truncated (a frame with fewer atom
        lines than announced, or a malformed header).
    """
    path = Path(path)
    if not path.is_file():
        raise DumpFormatError(f"{path}: no such dump file")
    lines = path.read_text().splitlines()
    frames: list[DumpFrame] = []
    i = 0

    def expect(prefix: str) -> None:
        if i >= len(lines) or not lines[i].startswith(prefix):
            got = lines[i] if i < len(lines) else "end of file"
            raise DumpFormatError(f"{path}:{i + 1}: expected '{prefix}', got '{got}'")

    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        expect("ITEM: TIMESTEP")
        try:
            timestep = int(lines[i + 1])
            i += 2
            expect("ITEM: NUMBER OF ATOMS")
            natoms = int(lines[i + 1])
            i += 2
            expect("ITEM: BOX BOUNDS")
            box = np.array([[float(v) for v in lines[i + 1 + k].split()[:2]]
                            for k in range(3)])
            i += 4
        except (IndexError, ValueError) as exc:
            raise DumpFormatError(f"{path}:{i + 1}: malformed frame header ({exc})") from None
        expect("ITEM: ATOMS")
        names = lines[i].split()[2:]
        i += 1
        rows = lines[i:i + natoms]
        if len(rows) < natoms:
            raise DumpFormatError(
                f"{path}: truncated frame at step {timestep}: {len(rows)} of {natoms} atom lines")
        try:
            data = np.array([[float(v) for v in r.split()] for r in rows]).reshape(natoms, len(names))
        except ValueError:
            raise DumpFormatError(
                f"{path}: frame at step {timestep} has rows that do not match "
                f"its {len(names)} columns") from None
        frames.append(DumpFrame(timestep, box, {n: data[:, k] for k, n in enumerate(names)}, path))
        i += natoms
    if not frames:
        raise DumpFormatError(f"{path}: no frames")
    return frames
