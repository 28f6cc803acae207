"""``python -m mrseat``: the command line (:func:`mrseat.cli.main`); Ctrl-C while it starts is one line too."""
import sys

try:
    from .cli import main
except KeyboardInterrupt:
    sys.stderr.write("mrseat: interrupted while starting; nothing was written\n")
    sys.exit(130)

sys.exit(main())
