"""``python -m training train|evaluate|predict ...``"""

from .cli import main

raise SystemExit(main())
