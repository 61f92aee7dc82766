"""The one check of an output path (``--out`` of render, inspect, export and preview).

Run before anything is written, it turns every path that cannot be written into a one-line
:class:`~synthgen.errors.UsageError` naming the flag: a file where a folder must go (or a
folder where a file must go), a file among the parents, a parent that is not writable.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

from synthgen.errors import UsageError


def check_output_path(out: str | os.PathLike, flag: str = "--out",
                      kind: Literal["directory", "file"] = "directory") -> None:
    """Refuse ``out`` when it cannot become a ``kind`` (a folder, or a file) written by this process.

    Raises
    ------
    UsageError
        ``out`` exists as the other kind, a parent is a file, or the nearest existing
        parent is not writable.
    """
    path = Path(out)
    if kind == "directory" and path.exists() and not path.is_dir():
        raise UsageError(f"{flag} {out}: exists and is not a directory")
    if kind == "file" and path.is_dir():
        raise UsageError(f"{flag} {out}: is a directory (expected a file name)")
    probe = path if kind == "directory" else path.parent
    while not probe.exists() and probe != probe.parent:
        if probe.is_symlink():   # a dangling link: nothing can be created through it
            raise UsageError(f"{flag} {out}: {probe} is a broken symbolic link")
        probe = probe.parent
    if not probe.is_dir():
        raise UsageError(f"{flag} {out}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise UsageError(f"{flag} {out}: {probe} is not writable")
