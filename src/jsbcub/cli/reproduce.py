"""`jsbcub reproduce [TARGET ...]`: regenerate the committed artifacts and diff them (the
targets, the diff and the install are jsbcub.reproduce)."""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

__all__ = ["add_parsers", "cmd_reproduce"]


def add_parsers(sub: Any) -> None:
    """Register `jsbcub reproduce` on the subcommand parser."""
    from .. import reproduce
    p = sub.add_parser("reproduce", help="regenerate the committed artifacts and diff them",
                       description=reproduce.__doc__.splitlines()[0])
    p.add_argument("targets", nargs="*", metavar="TARGET",
                   help="targets to run (default: all; see --list)")
    p.add_argument("--check", action="store_true",
                   help="exit 1 if any regenerated file differs from the committed one")
    p.add_argument("--ci", action="store_true",
                   help="only the targets that fit CI's time (see --list)")
    p.add_argument("--install", action="store_true",
                   help="replace the committed files by the regenerated ones, in dependency "
                        "order")
    p.add_argument("--budget", type=float, default=None, metavar="SECONDS",
                   help="run the targets outside --ci's set only while they fit: one whose "
                        "recorded runtime would end past SECONDS from the start is skipped "
                        "(said so; CI's slow checks run if time allows)")
    p.add_argument("--list", action="store_true", help="list the targets and exit")
    p.add_argument("--rtol", type=float, default=0.0,
                   help="relative tolerance on floats (default 0: the same bits)")
    p.add_argument("--out", default="runs/reproduce",
                   help="staging folder (one subfolder per target; default runs/reproduce)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=cmd_reproduce)


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Regenerate, compare, optionally install; exit 1 on differences with --check."""
    from ..errors import InputError
    from ..reproduce import (
        TARGETS,
        dependency_order,
        get_target,
        install_target,
        record_runtimes,
        recorded_runtimes,
        repo_root,
        run_target,
    )
    root = repo_root()
    if not (math.isfinite(args.rtol) and 0.0 <= args.rtol < 1.0):
        raise InputError(f"--rtol {args.rtol}: valid: a number in [0, 1)")
    budget = args.budget
    if budget is not None and not (math.isfinite(budget) and budget > 0):
        raise InputError(f"--budget {budget}: valid: a positive number of seconds")
    if budget is not None and args.install:
        raise InputError("--budget with --install: valid: one of them (an install regenerates "
                         "what it is asked to)")
    if args.list:
        times = recorded_runtimes(root)
        for t in TARGETS:
            rt = f"{times[t.name]:7.0f} s" if t.name in times else "      ? s"
            print(f"{t.name:<30}{'ci ' if t.ci else '   '}{rt}  {t.what}")
        return 0
    chosen = [get_target(n) for n in args.targets] if args.targets else list(TARGETS)
    if args.ci:
        chosen = [t for t in chosen if t.ci]
    out = Path(args.out)
    if not out.is_absolute():
        out = Path.cwd() / out
    results = []
    skipped: list[str] = []
    times = recorded_runtimes(root)
    start = time.perf_counter()
    order = dependency_order(chosen)
    if budget is not None:         # the CI set first, then the slow checks while they fit
        order = [t for t in order if t.ci] + [t for t in order if not t.ci]
    for t in order:
        if budget is not None and not t.ci:
            left = budget - (time.perf_counter() - start)
            need = times.get(t.name, math.inf)
            if need > left:
                skipped.append(t.name)
                if not args.json:
                    print(f"{t.name:<30}skipped (time: recorded {need:.0f} s, "
                          f"{max(left, 0.0):.0f} s of --budget left)")
                continue
        if not args.json:
            print(f"{t.name:<30}", end="", flush=True)
        r = run_target(t, out / t.name, root, args.rtol)
        results.append(r)
        if args.install and r.error is None:
            install_target(t, out / t.name, root)
        if not args.json:
            state = "same" if r.ok else ("FAILED " + (r.error or "") if r.error else
                                         f"DIFFERS ({len(r.differences)})")
            print(f"{state:<14}{r.wall_s:8.1f} s" + (" installed" if args.install and
                                                    r.error is None else ""))
            for d in r.differences[:8]:
                print(f"    {d}")
            if len(r.differences) > 8:
                print(f"    ... {len(r.differences) - 8} more")
    if args.install:
        record_runtimes(root, results)
    bad = [r for r in results if not r.ok]
    if args.json:
        print(json.dumps({"results": [r.to_dict() for r in results],
                          "skipped_for_time": skipped, "ok": not bad}, indent=2))
    else:
        print(f"{len(results) - len(bad)} of {len(results)} targets reproduce"
              + ("" if not bad else "; differ or failed: " + ", ".join(r.target for r in bad))
              + ("" if not skipped else f"; {len(skipped)} skipped for time: "
                 + ", ".join(skipped)))
    if any(r.error for r in results):
        return 1
    return 1 if (args.check and bad and not args.install) else 0
