"""One writer per dataset: an OS file lock held for the whole run.

The lock is ``flock`` on ``DIR/.synthgen.lock``.  The kernel drops it when the
holding process ends in any way (``kill -9`` included), so a lock left behind
by a killed run never blocks ``--resume``: the file may remain, the lock does not.
Workers spawned by the holder (``--workers``, Ray tasks on this machine) write
under the holder's lock and never take it themselves.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
from types import TracebackType

from synthgen.dataset.format import LOCK_FILE
from synthgen.errors import BusyError, OutputError


class DatasetLock:
    """Exclusive, non-blocking writer lock on a dataset folder (a context manager).

    Parameters
    ----------
    root : path
        The dataset folder; it must exist.
    flag : str
        The option that named the folder, for the error message (``--out``).

    Raises
    ------
    BusyError
        On entry, when another live process holds the lock; names its pid.
    """

    def __init__(self, root: str | os.PathLike, flag: str = "--out") -> None:
        self.path = Path(root) / LOCK_FILE
        self.flag = flag
        self._fd: int | None = None

    def acquire(self) -> "DatasetLock":
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise OutputError(f"{self.flag} {self.path.parent}: cannot create {LOCK_FILE} ({exc.strerror})") from exc
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_pid(fd)
            os.close(fd)
            who = f"process {holder}" if holder else "another process"
            raise BusyError(f"{self.flag} {self.path.parent}: the dataset is being written by {who}; "
                            f"wait for it to finish or choose another {self.flag}") from None
        # record who holds it, for the message above; only the holder ever writes the file
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "DatasetLock":
        return self.acquire()

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.release()


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode().strip()
        return int(text) if text else None
    except (OSError, ValueError):
        return None
