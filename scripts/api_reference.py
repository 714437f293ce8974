"""The API reference: HTML from the docstrings of jsbcub and every public module under it
(pdoc), in docs/api/ by default (generated, not committed; `make api`). Open
docs/api/index.html. The names a notebook imports are on the jsbcub page."""

from __future__ import annotations

import pkgutil
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import jsbcub  # noqa: E402
from jsbcub.scriptargs import script_parser  # noqa: E402


def public_modules() -> list[str]:
    """jsbcub, then its modules and packages whose dotted names have no part starting with
    an underscore (no ``_data``, ``__main__``, ``environment._check``), sorted."""
    found = {m.name for m in pkgutil.walk_packages(jsbcub.__path__, "jsbcub.")
             if not any(part.startswith("_") for part in m.name.split("."))}
    return ["jsbcub", *sorted(found)]


def main(argv: list[str] | None = None) -> int:
    args = script_parser(__doc__, default_out="docs/api").parse_args(argv)
    import pdoc
    with warnings.catch_warnings():
        # pdoc adds jsbcub's submodules named in its __all__ (trim, linearize) itself and
        # then warns that they are given again
        warnings.filterwarnings("ignore", message=r".*but a module with this name has already")
        # a NamedTuple's generated __init__ cannot resolve its string annotations
        warnings.filterwarnings("ignore", message=r"Error parsing type annotation .*FuzzyGains")
        pdoc.pdoc(*public_modules(), output_directory=Path(args.out))
    print(Path(args.out) / "index.html")
    return 0


if __name__ == "__main__":
    sys.exit(main())
