import pytest

pytest.importorskip("bpy", reason="Blender tests need the bpy module (pip install bpy==5.0.1)")
