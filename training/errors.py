"""Errors raised by the training CLI for bad user input."""

from __future__ import annotations


class UsageError(SystemExit):
    """Bad input from the user (missing data dir, not a dataset, missing checkpoint, bad config).

    It is a :class:`SystemExit` with exit status 2 (the argparse convention), so an
    uncaught one ends the program with status 2.  The CLI entry points catch it and
    print ``error: <message>`` on one line first.  It is always raised *before*
    anything is written to disk.

    Parameters
    ----------
    message : str
        One-line, human-readable description of the problem.
    """

    def __init__(self, message: str) -> None:
        super().__init__(2)
        self.message = message

    def __str__(self) -> str:
        return self.message
