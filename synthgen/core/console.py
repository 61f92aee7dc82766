"""Keeping the terminal readable: silence native libraries that print on their own.

Blender, Cycles and NVIDIA Warp (used by anny) write banners and device probes
straight to file descriptors 1 and 2 from C code, where Python's ``sys.stdout``
redirection cannot reach, so they are silenced at the file-descriptor level.
"""

from __future__ import annotations

import contextlib
import os
import sys
from typing import Iterator

#: Set to 1 to keep the native libraries' output (debugging).
LOG_ENV = "SYNTHGEN_BLENDER_LOG"


@contextlib.contextmanager
def native_output_silenced() -> Iterator[None]:
    """Send fds 1 and 2 to /dev/null inside the block, unless ``SYNTHGEN_BLENDER_LOG`` is set."""
    if os.environ.get(LOG_ENV):
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)
