"""--passes files without Blender: the flag, the format's writers and readers, verify and synthgen.torch."""

import numpy as np
import pytest

from synthgen.cli import main
from synthgen.dataset import format as fmt
from synthgen.dataset import open_dataset
from synthgen.dataset.verify import verify_dataset
from synthgen.render.passes import parse_passes
from synthgen.testing import write_fake_dataset


@pytest.mark.parametrize("value, message", [("foo", "--passes foo: unknown pass 'foo'"),
                                            ("normal,flw", "--passes normal,flw: unknown pass 'flw'")])
def test_bad_passes_exit_2_with_one_line_before_writing(tmp_path, capsys, value, message):
    out = tmp_path / "out"
    assert main(["render", "--passes", value, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and not out.exists()


def test_flow_needs_two_frames(tmp_path, capsys):
    assert main(["render", "--passes", "flow", "--frames", "1", "--out", str(tmp_path / "o")]) == 2
    assert "flow needs sequences of 2 or more frames" in capsys.readouterr().err


def test_parse_passes_is_canonical():
    assert parse_passes("flow,normal") == parse_passes("normal, FLOW,flow") == ("normal", "flow")
    assert parse_passes("") == parse_passes("none") == ()


def _with_passes(tmp_path):
    root = write_fake_dataset(tmp_path / "ds", sequences=1, frames=2, width=16, height=12, people=1)
    header = fmt.read_header(root)
    header["config"]["passes"] = ["normal", "flow"]
    fmt.write_json(root / fmt.DATASET_FILE, fmt.dataset_header(header["config"], header["roi_max_depth"]))
    for f in range(2):
        depth = fmt.read_pass(root, 0, f, "depth")
        normal = np.zeros(depth.shape + (3,), np.float32)
        normal[np.isfinite(depth)] = [0.0, -0.6, -0.8]
        fmt.write_exr(fmt.pass_path(root, 0, f, "normal"), normal, fmt.EXR_CHANNELS["normal"])
        for name, has in (("flow_fw", f == 0), ("flow_bw", f == 1)):
            flow = np.zeros(depth.shape + (2,), np.float32)
            fmt.write_exr(fmt.pass_path(root, 0, f, name), flow, ("u", "v"))
            fmt.write_png(fmt.pass_path(root, 0, f, f"{name}_valid"), np.full(depth.shape, 255 if has else 0, np.uint8))
    return root


def test_verify_reader_and_torch_see_the_new_passes(tmp_path):
    root = _with_passes(tmp_path)
    assert verify_dataset(root, workers=1).ok
    frame = open_dataset(root).frames(0)[0]
    assert frame.normal.shape == (12, 16, 3) and frame.flow_fw.shape == (12, 16, 2)
    assert frame.flow_fw_valid.all() and not frame.flow_bw_valid.any()
    assert open_dataset(root).header["passes"]["flow_fw"]["path"] == "sequences/SSSS/flow_fw/FFFFFF.exr"
    torch = pytest.importorskip("torch")
    from synthgen.torch import FrameDataset

    item = FrameDataset(root, passes=("depth", "normal", "flow_fw", "flow_fw_valid"))[0]
    assert item["normal"].shape == (3, 12, 16) and item["flow_fw"].shape == (2, 12, 16)
    assert item["flow_fw_valid"].dtype == torch.bool and item["flow_fw_valid"].shape == (1, 12, 16)


def test_verify_catches_bad_new_passes(tmp_path):
    root = _with_passes(tmp_path)
    flow = np.zeros((12, 16, 2), np.float32)
    flow[3, 4] = [np.nan, 0.0]
    fmt.write_exr(fmt.pass_path(root, 0, 0, "flow_fw"), flow, ("u", "v"))
    flow = np.zeros((12, 16, 2), np.float32)
    flow[0, 0] = [-5.0, 0.0]                                        # a valid pixel leaving the image
    fmt.write_exr(fmt.pass_path(root, 0, 1, "flow_bw"), flow, ("u", "v"))
    fmt.write_png(fmt.pass_path(root, 0, 1, "flow_fw_valid"), np.full((12, 16), 255, np.uint8))  # the last frame
    fmt.write_exr(fmt.pass_path(root, 0, 1, "normal"), np.ones((12, 16, 3), np.float32), ("X", "Y", "Z"))
    fmt.pass_path(root, 0, 0, "normal").unlink()
    text = "\n".join(str(p) for p in verify_dataset(root, workers=1).problems)
    for needle in ("flow_fw/000000.exr: 1 pixels not finite", "which has no next frame",
                   "valid pixels whose flow leaves the image", "neither a unit vector", "normal/000000.exr: missing"):
        assert needle in text, text


def test_webdataset_carries_the_new_passes(tmp_path):
    pytest.importorskip("webdataset")
    import json
    import tarfile

    from synthgen.tools.exports import export

    root = _with_passes(tmp_path)
    export("webdataset", root, tmp_path / "wds")
    index = json.loads((tmp_path / "wds" / "index.json").read_text())
    assert {"normal.exr", "flow_fw.exr", "flow_fw_valid.png", "flow_bw.exr", "flow_bw_valid.png"} <= set(index["members"])
    with tarfile.open(tmp_path / "wds" / index["shards"][0]["name"]) as tar:
        data = tar.extractfile("0000_000000.flow_fw.exr").read()
    assert data == fmt.pass_path(root, 0, 0, "flow_fw").read_bytes()
