import json

import numpy as np
import pytest

from synthgen.dataset import format as fmt
from synthgen.dataset import open_dataset


def test_png_and_exr_round_trip(tmp_path):
    rgb = np.random.default_rng(0).integers(0, 256, (6, 8, 3), dtype=np.uint8)
    inst = np.arange(48, dtype=np.uint16).reshape(6, 8) * 1000
    depth = np.linspace(0.5, 300, 48, dtype=np.float32).reshape(6, 8)
    depth[0, :3] = np.inf
    fmt.write_png(tmp_path / "rgb.png", rgb)
    fmt.write_png(tmp_path / "inst.png", inst)
    fmt.write_depth_exr(tmp_path / "d.exr", depth[:, ::-1])   # a strided view must still be written right
    np.testing.assert_array_equal(fmt.read_png(tmp_path / "rgb.png", "uint8"), rgb)
    np.testing.assert_array_equal(fmt.read_png(tmp_path / "inst.png", "uint16"), inst)
    np.testing.assert_array_equal(fmt.read_depth_exr(tmp_path / "d.exr"), depth[:, ::-1])
    assert not list(tmp_path.glob(".*tmp*")), "temporary files left behind"


def test_masks():
    depth = np.array([[1.0, np.inf], [250.0, 200.0]], dtype=np.float32)
    np.testing.assert_array_equal(fmt.sky_mask(depth), [[0, 255], [0, 0]])
    np.testing.assert_array_equal(fmt.roi_mask(depth, 200.0), [[255, 0], [0, 255]])


def test_errors_name_the_file(tmp_path):
    with pytest.raises(fmt.FormatError, match="missing"):
        fmt.read_depth_exr(tmp_path / "none.exr")
    (tmp_path / "bad.exr").write_bytes(b"not an exr")
    with pytest.raises(fmt.FormatError, match="bad.exr"):
        fmt.read_depth_exr(tmp_path / "bad.exr")
    (tmp_path / "bad.png").write_bytes(b"\x89PNG garbage")
    with pytest.raises(fmt.FormatError, match="bad.png"):
        fmt.read_png(tmp_path / "bad.png", "uint8")


def test_manifest_ignores_torn_line_and_dedups(tmp_path):
    fmt.append_manifest(tmp_path, {"sequence": 0, "frame": 0, "time_of_day": 12.0})
    fmt.append_manifest(tmp_path, {"sequence": 0, "frame": 1, "time_of_day": 12.0})
    fmt.append_manifest(tmp_path, {"sequence": 0, "frame": 1, "time_of_day": 13.0})
    with open(tmp_path / fmt.MANIFEST_FILE, "a") as f:
        f.write('{"sequence": 0, "fra')           # a crash mid-append
    entries = fmt.read_manifest(tmp_path)
    assert [(e["frame"], e["time_of_day"]) for e in entries] == [(0, 12.0), (1, 13.0)]


def test_reader_filters(tmp_path):
    fmt.write_json(tmp_path / fmt.DATASET_FILE, fmt.dataset_header({"x": 1}, 200.0))
    for seq, hour, people in [(0, 10.0, 3), (1, 22.0, 0), (2, 1.0, 7)]:
        fmt.append_manifest(tmp_path, {"sequence": seq, "frame": 0, "time_of_day": hour, "people": people,
                                       "visible_people": people})
    ds = open_dataset(tmp_path)
    assert len(ds) == 3 and ds.sequences == [0, 1, 2] and ds.roi_max_depth == 200.0
    assert [f.sequence for f in ds.frames(hours=(21, 2))] == [1, 2]
    assert [f.sequence for f in ds.frames(min_people=1)] == [0, 2]
    assert [f.sequence for f in ds.frames(sequence=[1, 2], max_people=3)] == [1]
    assert ds.class_map[0] == "sky" and ds.class_map[2] == "person"
    with pytest.raises(fmt.FormatError, match="missing"):
        ds.frames()[0].depth


def test_header_version_check(tmp_path):
    (tmp_path / fmt.DATASET_FILE).write_text(json.dumps({"format_version": "9.0"}))
    with pytest.raises(fmt.FormatError, match="not supported"):
        open_dataset(tmp_path)


@pytest.mark.parametrize("compact", [True, False], ids=["compact", "indented"])
def test_read_frame_origin_matches_a_full_parse(tmp_path, compact):
    """Scene, build and view come from the head and tail; every other layout is parsed whole."""
    people = [{"id": i, "position": [i * 0.5, 1.0, 0.0], "scene": "not this one", "build": 99} for i in range(50)]
    metas = {
        "writer": {"sequence": 3, "K": [[1.0, 0, 0]], "camera": {"mount": "mast", "scene": "nested"},
                   "seed": 7, "scene": "park", "people": people, "weather": {"kind": "fog"},
                   "build": 1, "view": 5},
        "no_build": {"seed": 7, "scene": "plaza", "people": people},          # before issue 22
        "nested_tail": {"scene": "street", "people": people, "x": {"build": 1, "view": 2}},
        "scene_after_people": {"people": people, "scene": "street", "build": 4, "view": 0},
        "null_build": {"scene": "park", "people": [], "build": None, "view": None},
        "clean_camera": {"sequence": 0, "seed": 1, "scene": "plaza", "people": people, "build": 0, "view": 0},
    }
    for name, meta in metas.items():
        path = tmp_path / f"{name}.json"
        fmt.write_json(path, meta, compact=compact)
        want = {k: meta.get(k) for k in ("scene", "camera", "build", "view")}
        assert fmt.read_frame_origin(path) == want, name
    with pytest.raises(fmt.FormatError, match="missing"):
        fmt.read_frame_origin(tmp_path / "absent.json")
    (tmp_path / "bad.json").write_text('{"scene": "park", "people": [1, 2')
    with pytest.raises(fmt.FormatError, match="invalid JSON"):
        fmt.read_frame_origin(tmp_path / "bad.json")
