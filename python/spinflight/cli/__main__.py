"""``python -m spinflight.cli`` runs the command line tool."""

import sys

from . import main

sys.exit(main())
