"""Mesh builders for what a scene contains: people (:mod:`.humans`) and props (:mod:`.props`)."""
