import pytest

from synthgen.errors import UsageError
from synthgen.render.config import RenderConfig, parse_resolution


@pytest.mark.parametrize("kw,match", [
    ({"crowd": -1}, "--crowd"), ({"crowd": 10**6}, "--crowd"), ({"hours": "lunch"}, "--hours"),
    ({"resolution": (0, 240)}, "--resolution"), ({"resolution": (320, -5)}, "--resolution"),
    ({"frames": 0}, "--frames"), ({"samples": 0}, "--samples"), ({"fps": 0}, "--fps"),
    ({"roi_max_depth": -1}, "--roi-max-depth"), ({"overwrite": True, "resume": True}, "exclude"),
])
def test_validate_rejects(tmp_path, kw, match):
    with pytest.raises(UsageError, match=match):
        RenderConfig(out=str(tmp_path / "o"), **kw).validate()


def test_output_that_is_a_file(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(UsageError, match="not a directory"):
        RenderConfig(out=str(tmp_path / "f")).validate()
    with pytest.raises(UsageError, match="not a directory"):
        RenderConfig(out=str(tmp_path / "f" / "sub")).validate()


@pytest.mark.parametrize("text", ["320", "axb", "0x10", "-3x4", "320x"])
def test_parse_resolution_rejects(text):
    with pytest.raises(UsageError):
        parse_resolution(text)


def test_parse_resolution():
    assert parse_resolution("160x120") == (160, 120)
    assert parse_resolution("640X480") == (640, 480)


def test_defaults_are_valid(tmp_path):
    RenderConfig(out=str(tmp_path / "x")).validate()
