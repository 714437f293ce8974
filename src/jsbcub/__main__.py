"""`python -m jsbcub ...`: the same as the `jsbcub` command."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
