"""``python -m imipath`` runs the command-line tool."""

import sys

from imipath.cli.main import main

sys.exit(main())
