"""``python -m mrseat.gen [--out DIR] [--check] [--only NAME]``: every firmware generator (:mod:`mrseat.gen`)."""
from __future__ import annotations

import sys

from mrseat.gen import firmware_generators
from mrseat.gen.contract import generator_main


def main(argv=None) -> int:
    """Write (or with ``--check`` compare) the firmware's generated files; exit 1 on a stale file, 2 on an error.

    Parameters
    ----------
    argv : list of str, optional
        the arguments (default: the command line's)
    """
    return generator_main("mrseat.gen", __doc__, firmware_generators(), argv)


if __name__ == "__main__":
    sys.exit(main())
