"""``python -m interchange`` runs the command-line interface."""

import sys

try:
    from interchange.cli import main
except KeyboardInterrupt:  # Ctrl-C while the engines load: the same one line as later
    print("interchange: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
