"""``python -m genie_inr`` runs the CLI."""

import sys

from genie_inr.cli.main import main

sys.exit(main())
