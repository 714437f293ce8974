"""`jsbcub build-aircraft`: render an aircraft's XML and its README's coefficient table from
its coefficients.toml; `jsbcub aircraft-compare`: the thesis, the calibrated model and the
geometry twin side by side (jsbcub.twins)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .args import add_aircraft, aircraft_of, command_provenance, subcommand

__all__ = ["cmd_build_aircraft", "cmd_aircraft_compare", "installed_aircraft_dir",
           "add_parsers"]


def installed_aircraft_dir(name: str = "j3cub") -> Path:
    """The installed aircraft folder (aircraft/NAME) that --install replaces files in."""
    try:
        from ..resources import aircraft_dir
        return Path(aircraft_dir()) / name
    except ImportError:
        from ..airframe import AIRCRAFT_DIR
        return AIRCRAFT_DIR / name


def cmd_build_aircraft(args: argparse.Namespace) -> int:
    """Render NAME.xml, the aircraft README's coefficient table from coefficients.toml
    (or --coefficients FILE) and Systems/jsbcub_autopilot.xml (jsbcub.native's loops) into
    exactly --out (default runs/aircraft); --install replaces them in aircraft/NAME/."""
    from ..airframe import load_airframe, render_aircraft_xml
    from ..io import check_out_dir, output_set, write_text
    from ..native import SYSTEM_FILE, render_autopilot_system
    from ..provenance import write_provenance
    name = aircraft_of(args)
    out = check_out_dir(args.out)
    installed = installed_aircraft_dir(name)
    a = load_airframe(Path(args.coefficients) if args.coefficients else None, aircraft=name)
    xml = render_aircraft_xml(a, name=name, description=_description(installed / f"{name}.xml"))
    readme = _readme_with_table(a, installed / "README.md")
    system = f"Systems/{SYSTEM_FILE}.xml"
    autopilot = render_autopilot_system()
    with output_set(out) as stage:
        write_text(stage / f"{name}.xml", xml)
        write_text(stage / "README.md", readme)
        (stage / "Systems").mkdir()
        write_text(stage / system, autopilot)
        write_provenance(stage, command_provenance(args))
    print(f"wrote {out / f'{name}.xml'}, {out / 'README.md'}, {out / system}, "
          f"{out / 'provenance.json'}")
    if args.install:
        with output_set(installed) as stage:
            write_text(stage / f"{name}.xml", xml)
            write_text(stage / "README.md", readme)
            (stage / "Systems").mkdir()
            write_text(stage / system, autopilot)
        print(f"installed {installed / f'{name}.xml'}, {installed / 'README.md'}, "
              f"{installed / system}")
    return 0


def _description(xml: Path) -> str | None:
    """The header description of the installed XML (kept on re-render; j3cub's default
    when there is none)."""
    import re
    if xml.name == "j3cub.xml" or not xml.is_file():
        return None
    m = re.search(r"<description>(.*?)</description>", xml.read_text(), re.S)
    return m.group(1) if m else None


def _readme_with_table(a, readme: Path) -> str:
    """The aircraft README with its coefficient table (between the markers) re-rendered."""
    from ..airframe import render_coefficient_table
    begin, end = "<!-- coefficients:begin -->", "<!-- coefficients:end -->"
    text = readme.read_text() if readme.exists() else f"{begin}\n{end}\n"
    if begin not in text or end not in text:
        raise ValueError(f"{readme} lacks the markers {begin} ... {end}")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + render_coefficient_table(a) + end + tail


def cmd_aircraft_compare(args: argparse.Namespace) -> int:
    """The thesis, the calibrated model and the geometry twin side by side: a table, or
    --json; --out DIR writes aircraft_twins.json there (the reproduce target)."""
    from ..io import check_out_dir, output_set, write_json
    from ..twins import twins_markdown, twins_table
    out = check_out_dir(args.out) if args.out else None
    d = twins_table(args.aircraft or ("j3cub", "j3cub_geometry"), args.airspeed,
                    args.altitude)
    prov = command_provenance(args)
    if out is not None:
        with output_set(out) as stage:
            write_json(stage / "aircraft_twins.json", d | {"provenance": prov})
    if args.json:
        print(json.dumps(d | {"provenance": prov}, indent=2))
    else:
        print(twins_markdown(d), end="")
    return 0


def add_parsers(sub: Any) -> None:
    """Register `build-aircraft` and `aircraft-compare` on the jsbcub subcommand parser."""
    from .args import add_trim_point
    sp = subcommand(sub, "build-aircraft", "render an aircraft XML from its coefficients.toml",
                    "Writes NAME.xml, README.md (the aircraft README with its coefficient "
                    "table re-rendered) and provenance.json into exactly --out; the committed "
                    "aircraft/NAME/ files change only with --install. The geometry twin's "
                    "coefficients.toml itself comes from scripts/build_geometry_twin.py.")
    add_aircraft(sp)
    sp.add_argument("--coefficients", default=None, metavar="FILE",
                    help="the coefficients TOML to render (default "
                         "aircraft/NAME/coefficients.toml)")
    sp.add_argument("--out", default="runs/aircraft",
                    help="output folder, exactly (default runs/aircraft)")
    sp.add_argument("--install", action="store_true",
                    help="also replace aircraft/NAME/NAME.xml and README.md")
    sp.set_defaults(func=cmd_build_aircraft)
    sp = subcommand(sub, "aircraft-compare",
                    "thesis, calibrated model and geometry twin side by side",
                    "Trims each aircraft, linearises it and prints its derivatives and five "
                    "modes beside the thesis's modes (jsbcub.twins); --out DIR writes "
                    "aircraft_twins.json.")
    add_trim_point(sp, json_help="print the table as one JSON object (with provenance)")
    sp.add_argument("--aircraft", action="append", default=None, metavar="NAME",
                    help="an aircraft to compare (repeatable; default j3cub and "
                         "j3cub_geometry)")
    sp.add_argument("--out", default=None, help="folder for aircraft_twins.json (exactly)")
    sp.set_defaults(func=cmd_aircraft_compare)
