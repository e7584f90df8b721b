"""``python -m repertoire`` runs the ``repertoire`` command."""

import sys

from repertoire.cli import main

sys.exit(main())
