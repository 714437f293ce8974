"""The two kinds of failure a jsbcub command reports without a traceback.

- :class:`InputError` (exit code :data:`EXIT_INPUT`, 2): bad input -- a file, a key path in
  it, or an argument -- with what would be valid, on one line. Every input error of the
  library (scenario, gain, tuned, schedule, ANFIS, aircraft data, GA checkpoint, run
  options) is an InputError, so that one handler catches them all; it is also a
  ValueError, as the hand-written checks it replaces raised.
- :class:`DivergenceError` (exit code :data:`EXIT_DIVERGED`, 3): valid input whose flight
  genuinely went non-finite; says at which time and in which states. Its own exit code so
  that a script can tell "your file is wrong" from "your controller is unstable".

Exit codes of every jsbcub command: 0 success, 1 a check that found differences (e.g.
``reproduce --check``), 2 bad input (also argparse's own usage errors, and output paths
that cannot be written), 3 a diverged flight.
"""

from __future__ import annotations

__all__ = ["InputError", "ScenarioError", "DivergenceError", "EXIT_INPUT", "EXIT_DIVERGED",
           "one_line", "describe_os_error"]

EXIT_INPUT = 2
EXIT_DIVERGED = 3


def one_line(text: object) -> str:
    """`text` with its line breaks folded into "; " (messages are one line on stderr)."""
    parts = [p.strip() for p in str(text).splitlines() if p.strip()]
    return "; ".join(parts)


class InputError(ValueError):
    """Bad input: ``"<file>: <key.path>: <what is wrong>; valid: <what is valid>"``."""

    def __init__(self, message: str) -> None:
        super().__init__(one_line(message))


class ScenarioError(InputError):
    """An invalid scenario file: names the file, the key path and what is valid (exit 2)."""


class DivergenceError(RuntimeError):
    """A flight whose state went non-finite: the time (s) and the states that did.

    ``time_s`` and ``states`` hold them for a program; the message says them for a user."""

    def __init__(self, message: str, time_s: float | None = None,
                 states: tuple[str, ...] = ()) -> None:
        super().__init__(one_line(message))
        self.time_s = time_s
        self.states = tuple(states)


_OS_VALID = {FileNotFoundError: "an existing path", PermissionError: "a path this user may "
             "read or write", NotADirectoryError: "a folder there (a file is in the way)",
             IsADirectoryError: "a file path, not a folder", FileExistsError: "a path not "
             "already taken"}


def describe_os_error(e: OSError) -> str:
    """One line for an OS error of an input or output path: the path, what went wrong,
    what would be valid."""
    if e.filename is None:
        return one_line(e)
    what = e.strerror or type(e).__name__
    where = f"{e.filename}" + (f" -> {e.filename2}" if e.filename2 else "")
    valid = next((v for t, v in _OS_VALID.items() if isinstance(e, t)), "a usable path")
    return f"{where}: {what.lower() if what[:1].isupper() else what}; valid: {valid}"
