"""``python -m coop``: see :mod:`coop.cli`."""
import sys

from coop.cli import main

sys.exit(main())
