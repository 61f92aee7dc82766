"""Numpy-only foundations: geometry, polygons, camera, time of day and label constants."""
