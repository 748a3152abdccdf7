"""``python -m evomorph.cli``: the ``evomorph`` command."""

import sys

from evomorph.cli import main

sys.exit(main())
