"""``python -m interchange`` runs the command-line interface."""

import sys

from interchange.cli import main

sys.exit(main())
