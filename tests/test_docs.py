"""docs/thesis.md is the repository's own record of the thesis facts: nothing may cite a file
outside the clone instead, its anchors must exist, and its checked tables must agree with the
constants the code uses."""

from __future__ import annotations

import json
import math
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "thesis.md"
REL = 1e-9          # the docs print the code's constants in full: equal to round-off

# Built from pieces so that this file does not match itself.
FORBIDDEN = ("../" + "shared", "thesis-" + "digest")
FORBIDDEN_RE = re.compile(r"\bdigest\s+(?:sec|section)s?\.?\s*\d", re.IGNORECASE)
EXEMPT: frozenset[str] = frozenset()   # no tracked file may cite them, docs/ included
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _tracked() -> list[str]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                             check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError):
        pytest.skip("not a git checkout (or git missing): nothing tracked to scan")
    return [f for f in out.decode().split("\0") if f]


def _text(rel: str) -> str | None:
    p = ROOT / rel
    if not p.is_file():          # deleted in the work tree, not yet committed
        return None
    return p.read_bytes().decode("utf-8", errors="ignore")


def test_no_tracked_file_cites_material_outside_the_clone():
    bad = []
    for rel in _tracked():
        if rel in EXEMPT or (text := _text(rel)) is None:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if any(s in line for s in FORBIDDEN) or FORBIDDEN_RE.search(line):
                bad.append(f"{rel}:{n}: {line.strip()[:120]}")
    assert not bad, "cite docs/thesis.md instead:\n" + "\n".join(bad)


def _slug(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    s = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return s.replace(" ", "-")


def _anchors() -> set[str]:
    return {_slug(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.+)$", DOC.read_text(),
                                                   re.MULTILINE)}


def test_every_cited_anchor_of_the_thesis_page_exists():
    anchors = _anchors()
    assert {"trim", "modes", "contradictions", "classical-loops", "table-6"} <= anchors
    cited = []
    for rel in _tracked():
        if (text := _text(rel)) is None:
            continue
        cited += [(rel, a) for a in re.findall(r"docs/thesis\.md#([\w-]+)", text)]
    cited += [("docs/thesis.md", a) for a in re.findall(r"\]\(#([\w-]+)\)", DOC.read_text())]
    assert cited, "nothing cites docs/thesis.md by section"
    missing = sorted({f"{rel}: #{a}" for rel, a in cited if a not in anchors})
    assert not missing, "anchors not in docs/thesis.md:\n" + "\n".join(missing)


def _table(marker: str) -> list[list[str]]:
    """The rows (cells) of the markdown table right after `<!-- checked: marker -->`."""
    lines = DOC.read_text().splitlines()
    tag = f"<!-- checked: {marker} -->"
    assert lines.count(tag) == 1, f"docs/thesis.md needs exactly one {tag!r}"
    i = lines.index(tag) + 1
    rows = []
    while i < len(lines) and lines[i].startswith("|"):
        rows.append([c.strip() for c in lines[i].strip().strip("|").split("|")])
        i += 1
    assert len(rows) > 2, f"no table after {tag!r}"
    return rows[2:]                      # drop the header and the |---| line


def _row(rows: list[list[str]], key: str, first: str | None = None) -> list[str]:
    hits = [r for r in rows if f"`{key}`" in " ".join(r[:2])
            and (first is None or r[0] == first)]
    assert len(hits) == 1, f"{len(hits)} rows for {first or ''} `{key}` in docs/thesis.md"
    return hits[0]


def _keys(rows: list[list[str]], first: str | None = None) -> set[str]:
    return {k for r in rows if first is None or r[0] == first
            for k in re.findall(r"`(\w+)`", " ".join(r[:2]))}


def _assert_printed(row: list[str], value: float, what: str, alt: tuple[float, ...] = ()):
    nums = [float(x) for x in NUMBER.findall(" ".join(row))]
    ok = any(math.isclose(x, v, rel_tol=REL, abs_tol=1e-12) for x in nums
             for v in (value, *alt))
    assert ok, f"docs/thesis.md: {what} = {value!r} not printed in row {row}"


def test_thesis_modes_in_the_docs_are_the_codes():
    from jsbcub.modes import THESIS_MODES
    rows = _table("jsbcub.modes.THESIS_MODES")
    assert _keys(rows) == set(THESIS_MODES)
    for name, d in THESIS_MODES.items():
        row = _row(rows, name)
        ev = d["eigenvalue"]
        _assert_printed(row, ev.real, f"{name} eigenvalue real part")
        if ev.imag:
            _assert_printed(row, ev.imag, f"{name} eigenvalue imaginary part")
        for k in ("wn_radps", "zeta", "time_constant_s"):
            if k in d:
                _assert_printed(row, d[k], f"{name} {k}")


def test_effectiveness_trim_and_anfis_rmse_in_the_docs_are_the_codes():
    from jsbcub.anfis.control import THESIS_RMSE
    from jsbcub.cli import THESIS_TRIM
    from jsbcub.modes import THESIS_EFFECTIVENESS
    for marker, consts in (("jsbcub.modes.THESIS_EFFECTIVENESS", THESIS_EFFECTIVENESS),
                           ("jsbcub.cli.THESIS_TRIM", THESIS_TRIM),
                           ("jsbcub.anfis.control.THESIS_RMSE", THESIS_RMSE)):
        rows = _table(marker)
        assert set(consts) <= _keys(rows), marker
        for k, v in consts.items():
            # an angle held in rad may be printed in deg, as the thesis prints it
            alt = (math.degrees(v),) if k.endswith("_rad") else ()
            _assert_printed(_row(rows, k), v, f"{marker}[{k!r}]", alt)


def test_thesis_gains_and_table_6_in_the_docs_are_the_codes():
    from jsbcub.tuning import AXES
    rows = _table("controllers/thesis.json")
    loops = json.loads((ROOT / "controllers" / "thesis.json").read_text())["loops"]
    assert _keys(rows) == set(loops)
    for name, loop in loops.items():
        for k, v in loop["gains"].items():
            _assert_printed(_row(rows, name), v, f"thesis.json {name}.{k}")
    rows = _table("jsbcub.tuning.AXES thesis rows")
    for axis in AXES.values():
        assert _keys(rows, axis.name) == set(axis.thesis), axis.name
        for label, vals in axis.thesis.items():
            row = _row(rows, label, axis.name)
            for k, v in vals.items():
                if v is not None:
                    _assert_printed(row, v, f"AXES[{axis.name!r}].thesis[{label!r}][{k!r}]")
