"""``python -m gaitopt.cli ARGS``: the ``gaitopt`` command."""

import sys

from gaitopt.cli import main

sys.exit(main())
