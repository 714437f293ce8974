"""What made an output: one `provenance` object for every JSON output and run folder.

    provenance(command=None, scenario=None, seeds=None, extra=None) -> dict

    {"jsbcub": "0.1.0",
     "git": {"commit": "<40 hex>" | "unknown", "dirty": true | false | null},
     "versions": {"python", "jsbsim", "numpy", "scipy", "control", "scikit-fuzzy",
                  "matplotlib"},                       (null for a package not installed)
     "platform": "Linux-...",
     "command": "jsbcub fly pitch_step --json",        (sys.argv unless given)
     "date": "2025-01-31T12:00:00+00:00",              (UTC, seconds)
     "scenario": {"file": "...", "sha256": "..."} | null,
     "seeds": {"turbulence": 11, ...},
     ...extra}                                          (caller's fields: made_by, ga_config)

Everything volatile (date, commit, versions, wall times, command line) lives here and
nowhere else in an output, so regenerated artifacts can be diffed with `provenance`
ignored. The git fields describe the source tree only when jsbcub runs from a checkout
(src/jsbcub inside a git work tree); installed from a wheel they are "unknown"/null. It
never fails: anything it cannot find is reported as unknown.
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import platform
import shlex
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["provenance", "git_info", "package_versions", "sha256_file", "PACKAGES",
           "write_provenance"]

#: Distributions whose versions are recorded (distribution names, as pip knows them).
PACKAGES = ("jsbsim", "numpy", "scipy", "control", "scikit-fuzzy", "matplotlib")


@functools.lru_cache(maxsize=1)
def git_info() -> dict[str, Any]:
    """{"commit", "dirty"} of the checkout jsbcub runs from; ("unknown", None) otherwise.

    Cached: the state at the first call (before the command wrote anything) is reported."""
    unknown: dict[str, Any] = {"commit": "unknown", "dirty": None}
    try:
        root = Path(__file__).resolve().parents[2]
        # a wheel in a venv inside some repository must not report that repository
        if not ((root / ".git").exists() and (root / "pyproject.toml").is_file()
                and (root / "src" / "jsbcub").is_dir()):
            return unknown

        def git(*argv: str) -> str:
            return subprocess.run(["git", "-C", str(root), *argv], capture_output=True,
                                  text=True, check=True, timeout=10).stdout.strip()

        if Path(git("rev-parse", "--show-toplevel")).resolve() != root:
            return unknown
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
        return {"commit": commit or "unknown", "dirty": dirty if commit else None}
    except Exception:           # noqa: BLE001 - provenance never stops a command
        return unknown


@functools.lru_cache(maxsize=1)
def package_versions() -> dict[str, str | None]:
    """Python's and the main dependencies' versions (None: not installed)."""
    from importlib import metadata
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except Exception:       # noqa: BLE001
            out[name] = None
    return out


def sha256_file(path: Path | str) -> str | None:
    """SHA-256 of a file's bytes, None if it cannot be read."""
    try:
        h = hashlib.sha256()
        with open(path, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
        return h.hexdigest()
    except OSError:
        return None


def _version() -> str:
    try:
        from . import __version__
        return str(__version__)
    except Exception:           # noqa: BLE001
        return "unknown"


def _command(command: str | Sequence[str] | None) -> str:
    if isinstance(command, str):
        return command
    if command is not None:
        return shlex.join(str(a) for a in command)
    argv = list(sys.argv)
    if argv:
        argv[0] = Path(argv[0]).name
    return shlex.join(argv)


def provenance(*, command: str | Sequence[str] | None = None,
               scenario: Path | str | None = None,
               seeds: Mapping[str, int | None] | None = None,
               extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The provenance object (see the module docstring). `command`: the command line (a
    string, or argv joined shell-quoted); default sys.argv. `scenario`: a scenario file,
    recorded with its SHA-256. `seeds`: the seeds the output depends on. `extra`: the
    caller's own fields, added last (they win over a standard key of the same name)."""
    out: dict[str, Any] = {
        "jsbcub": _version(),
        "git": dict(git_info()),
        "versions": dict(package_versions()),
        "platform": platform.platform(),
        "command": _command(command),
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "scenario": None if scenario is None else {"file": str(scenario),
                                                   "sha256": sha256_file(scenario)},
        "seeds": {str(k): (None if v is None else int(v)) for k, v in (seeds or {}).items()},
    }
    out.update(dict(extra or {}))
    return out


def write_provenance(directory: Path | str, prov: Mapping[str, Any]) -> Path:
    """``<directory>/provenance.json``: the run folder's provenance, as one object
    ``{"provenance": {...}}`` (the key every JSON output carries)."""
    from .io import write_json
    return write_json(Path(directory) / "provenance.json", {"provenance": dict(prov)})
