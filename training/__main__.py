"""``python -m training train|evaluate|predict|experiment ...``"""

import sys

from .cli import main

sys.exit(main())
