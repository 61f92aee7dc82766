"""The one error hierarchy of synthgen.

Every error synthgen raises on purpose derives from :class:`SynthgenError` and
carries a single-line message that names what was wrong: the flag, the file or
the key path, and the value.  The command line prints that line and exits with
:attr:`SynthgenError.exit_code`; library callers catch the class they care about.

=======================  =====  ==============================================
class                    exit   raised for
=======================  =====  ==============================================
:class:`UsageError`      2      bad input: a flag, a preset key, a config value
:class:`DataError`       2      a dataset or file on disk that breaks its contract
:class:`BusyError`       2      the output is being written by another process
:class:`OutputError`     1      the environment failed a write (disk full, permissions)
=======================  =====  ==============================================

Bad input is always detected before anything is written.
"""

from __future__ import annotations


class SynthgenError(Exception):
    """Base of every deliberate synthgen error; ``str(error)`` is one line."""

    exit_code: int = 1


class UsageError(SynthgenError, ValueError):
    """Invalid user input (a flag, a preset or config key, a value); nothing was written."""

    exit_code = 2


class DataError(SynthgenError, ValueError):
    """A dataset, checkpoint or input file that does not follow its documented format."""

    exit_code = 2


class BusyError(UsageError):
    """The output folder is locked by another running synthgen process."""


class OutputError(SynthgenError, OSError):
    """Writing failed for a reason outside synthgen (disk full, folder unwritable).

    What was complete before the failure stays valid; the message says how to continue.
    """

    exit_code = 1


class Interrupted(SynthgenError):
    """The run was stopped by a signal (Ctrl-C: SIGINT, or SIGTERM); exit code 128 + the signal number.

    What was complete stays valid; for a render the message says how many frames are
    complete and that ``--resume`` continues.
    """

    def __init__(self, signum: int, message: str | None = None) -> None:
        import signal

        self.signum = int(signum)
        self.exit_code = 128 + self.signum
        name = signal.Signals(self.signum).name if self.signum in signal.Signals._value2member_map_ else str(signum)
        super().__init__(message or f"interrupted ({name})")

    def __reduce__(self):   # keep signum across processes (a --workers task raising it)
        return (type(self), (self.signum, str(self)))
