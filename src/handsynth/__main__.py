"""``python -m handsynth`` runs the command line."""

import sys

from handsynth.cli import main

sys.exit(main())
