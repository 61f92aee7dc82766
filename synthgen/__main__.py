"""``python -m synthgen`` = the ``synthgen`` command."""

import sys

from synthgen.cli import main

sys.exit(main())
