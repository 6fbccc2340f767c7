"""``python -m coop``: see :mod:`coop.cli`."""

import os
import signal
import sys

# coop.interrupts.NOTHING_FOUND, written out: it must exist before anything is imported
MESSAGE = "coop: interrupted before any result was found"

try:  # an interrupt while the libraries load is an interrupt too, not a traceback
    from coop import interrupts
    from coop.cli import main
except KeyboardInterrupt:
    print(MESSAGE, file=sys.stderr)
    sys.exit(130)

try:
    # installed here too, so that main() puts back this handler, which ignores Ctrl-C once
    # main has called interrupts.finish(): the result is out up to the exit
    interrupts.install()
    code = main()
except KeyboardInterrupt:  # an interrupt that escaped main (it catches its own): still one line
    print(MESSAGE, file=sys.stderr)
    code = 130
signal.signal(signal.SIGINT, signal.SIG_IGN)  # finished: an interrupt at the exit changes nothing
if code == 130:
    # Interrupted: leave at once with 130. The interpreter's own exit would re-raise a SIGINT it
    # noted during the run and end the process killed by it (-2), seen once in CI at 0.5 s into
    # a switched study after the one-line message had been printed.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(130)
sys.exit(code)
