"""The scene presets shipped with synthgen, installed as the package ``synthgen.scenes``.

Each ``*.toml`` file here is one preset (see ``docs/presets.md``); this file only makes
the folder a regular package so that :mod:`synthgen.scene.catalog` finds the presets
through :mod:`importlib.resources` in editable installs as well as in wheels.
"""
