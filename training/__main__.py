"""``python -m training train|evaluate|predict|experiment|localize ...``"""

import sys

from .cli import main

sys.exit(main())
