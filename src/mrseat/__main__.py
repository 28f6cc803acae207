"""``python -m mrseat``: the command line (:func:`mrseat.cli.main`); Ctrl-C while it starts is one line too."""
import sys

from .interrupts import INTERRUPTED, exit_with

try:
    from .cli import main
except KeyboardInterrupt:
    sys.stderr.write("mrseat: interrupted while starting; nothing was written\n")
    exit_with(INTERRUPTED)

exit_with(main())
