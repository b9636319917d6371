"""``python -m dipc``: the command line (:func:`dipc.cli.main`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
