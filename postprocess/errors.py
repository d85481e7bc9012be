"""The project's one exception base class."""
from __future__ import annotations


class HearthError(Exception):
    """Every error of the project that a command line reports as one line:
    a file that cannot be read as what it should be, a parameter out of range,
    a run directory of the wrong kind.  The message names the file, and where
    it applies the key or column and the value."""
