"""``python -m coop``: see :mod:`coop.cli`."""

import signal
import sys

try:  # an interrupt while the libraries load is an interrupt too, not a traceback
    from coop.cli import main
except KeyboardInterrupt:
    print("coop: interrupted before any result was found", file=sys.stderr)
    sys.exit(130)

code = main()
signal.signal(signal.SIGINT, signal.SIG_IGN)  # finished: an interrupt at the exit changes nothing
sys.exit(code)
