"""Regenerate the thesis figure group 'modal' (PNGs + summary.json with provenance), by
default under out/validate/modal.

The same as `jsbcub validate modal --out out/validate/modal`; the options below are passed on
(the values are checked there: SI units, one-line errors, exit 2 on bad input).
"""

import sys

from jsbcub.scriptargs import figure_group_main

if __name__ == "__main__":
    sys.exit(figure_group_main("modal", __doc__))
