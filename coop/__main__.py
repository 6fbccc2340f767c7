"""``python -m coop``: see :mod:`coop.cli`."""
import sys

try:   # an interrupt while the libraries load is an interrupt too, not a traceback
    from coop.cli import main
except KeyboardInterrupt:
    print("coop: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
