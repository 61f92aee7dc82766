"""Build anny's model cache once: ``python -m synthgen.assets.bodies.build_cache`` (run by scripts/setup.sh).

Renders with ``--people anny`` refuse to start without it rather than build ~1.4 GB
silently in the middle of a render.
"""

from __future__ import annotations

import time


def main() -> None:
    from synthgen.assets.bodies import anny_model

    start = time.time()
    where = anny_model.build_cache(progress=lambda line: print(line, flush=True))
    print(f"anny cache ready in {where} ({time.time() - start:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
