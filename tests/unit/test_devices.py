"""``--device``: the selection logic on mocked device lists (no Blender), and the error path."""

from __future__ import annotations

import sys
import types

import pytest

from synthgen.backends import check_device, resolve_device
from synthgen.backends.devices import Device, DeviceChoice, devices_from_cycles, select_device
from synthgen.cli import main
from synthgen.errors import UsageError
from synthgen.render.config import RenderConfig

CPU = Device("Intel Xeon Processor", "CPU", "CPU")
CUDA = [Device(f"NVIDIA H100 #{k}", "CUDA", f"CUDA_{k}") for k in range(2)]
OPTIX = [Device(f"NVIDIA H100 #{k}", "OPTIX", f"OPTIX_{k}") for k in range(2)]
HIP = [Device("AMD Instinct MI300X", "HIP", "HIP_0")]
ONEAPI = [Device("Intel Arc A770", "ONEAPI", "ONEAPI_0")]


@pytest.mark.parametrize("available,kind", [
    ([CPU, *CUDA, *OPTIX], "optix"),          # OptiX before CUDA on the same cards
    ([CPU, *CUDA], "cuda"),
    ([CPU, *HIP, *ONEAPI], "hip"),
    ([CPU, *ONEAPI], "oneapi"),
    ([CPU], "cpu"),
    ([], "cpu"),
])
def test_auto_prefers_optix_cuda_hip_oneapi_cpu(available, kind):
    choice = select_device("auto", available)
    assert choice.kind == kind
    assert all(d.type == choice.type for d in choice.devices)
    assert bool(choice.devices) == (kind != "cpu")


def test_auto_takes_every_gpu_of_the_kind():
    choice = select_device("auto", [CPU, *OPTIX, *CUDA])
    assert choice.devices == tuple(OPTIX)
    assert choice.describe() == "OptiX: NVIDIA H100 #0, NVIDIA H100 #1"


def test_explicit_kind_present():
    assert select_device("cuda", [CPU, *OPTIX, *CUDA]).devices == tuple(CUDA)
    assert select_device("CPU", [CPU, *CUDA]) == DeviceChoice("cpu")


@pytest.mark.parametrize("kind", ["cuda", "optix", "hip", "oneapi"])
def test_explicit_kind_absent_is_one_line_naming_the_flag(kind):
    with pytest.raises(UsageError) as exc:
        select_device(kind, [CPU])
    message = str(exc.value)
    assert f"--device {kind}" in message and "\n" not in message


def test_absent_kind_names_what_was_found():
    with pytest.raises(UsageError, match="found HIP"):
        select_device("cuda", [CPU, *HIP])


def test_unknown_value():
    with pytest.raises(UsageError, match="--device 'metal'"):
        select_device("metal", [CPU])


def test_pinned_round_robin_one_gpu_per_worker():
    choice = select_device("optix", OPTIX)
    assert [choice.pinned(w).devices for w in range(3)] == [(OPTIX[0],), (OPTIX[1],), (OPTIX[0],)]
    assert DeviceChoice("cpu").pinned(5) == DeviceChoice("cpu")


def test_devices_from_cycles_tuples_and_entries():
    entry = types.SimpleNamespace(name="GPU", type="CUDA", id="CUDA_0")
    listed = devices_from_cycles([("Intel", "CPU", "CPU", False, False), entry])
    assert listed == [Device("Intel", "CPU", "CPU"), Device("GPU", "CUDA", "CUDA_0")]


def test_non_cycles_backend_takes_no_gpu():
    with pytest.raises(UsageError, match="--device cuda"):
        check_device("raster", "cuda")
    check_device("raster", "auto")
    assert resolve_device("raster", "auto") is None


def test_cpu_needs_no_probe():
    check_device("cycles", "cpu")
    assert resolve_device("cycles", "cpu") == DeviceChoice("cpu")


@pytest.fixture
def no_gpu(monkeypatch):
    """A Cycles backend module whose probe finds only the CPU (no bpy needed)."""
    fake = types.ModuleType("synthgen.backends.cycles")
    fake.probe_device = lambda requested: select_device(requested, [CPU])
    monkeypatch.setitem(sys.modules, "synthgen.backends.cycles", fake)


def test_validate_refuses_an_absent_gpu(no_gpu, tmp_path):
    with pytest.raises(UsageError, match="--device cuda"):
        RenderConfig(out=str(tmp_path / "o"), device="cuda").validate()
    RenderConfig(out=str(tmp_path / "o"), device="auto").validate()
    # on a Ray cluster the GPUs are on the nodes: not probed here
    RenderConfig(out=str(tmp_path / "o"), device="cuda", ray="auto").validate()


@pytest.mark.parametrize("device", ["cuda", "optix", "hip", "oneapi", "tpu"])
def test_cli_absent_gpu_exits_2_with_one_line_and_writes_nothing(no_gpu, tmp_path, capsys, device):
    out = tmp_path / "out"
    code = main(["render", "--device", device, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("synthgen render: error: --device") and device in err[0], err
    assert not out.exists()
