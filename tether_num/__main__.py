"""``python -m tether_num`` runs the ``tether`` command line."""

import sys

from .cli import main

sys.exit(main())
