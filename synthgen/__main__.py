"""``python -m synthgen`` = the ``synthgen`` command."""

import sys

from .cli import main

sys.exit(main())
