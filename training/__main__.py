"""``python -m training train|evaluate|predict|experiment ...``"""

from .cli import main

raise SystemExit(main())
