"""Choosing the Cycles compute device: pure logic over a device list (no bpy).

The Cycles backend probes what Blender finds (:func:`synthgen.backends.cycles.available_devices`)
and hands the list to :func:`select_device`; keeping the choice here lets tests run it on a
mocked list without Blender.

``--device`` values and what they select:

=========  ========================================================================
value      devices
=========  ========================================================================
``auto``   the first kind present in the order OptiX > CUDA > HIP > oneAPI > CPU
``cpu``    the CPU (always present)
``optix``  every NVIDIA GPU through OptiX (RTX cards and later)
``cuda``   every NVIDIA GPU through CUDA
``hip``    every AMD GPU through HIP
``oneapi`` every Intel GPU through oneAPI
=========  ========================================================================

A GPU kind that is asked for by name but absent is a :class:`~synthgen.errors.UsageError`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterable, Sequence

from synthgen.errors import UsageError

#: ``--device`` value -> Cycles compute device type.
DEVICE_TYPES: dict[str, str] = {"cpu": "CPU", "optix": "OPTIX", "cuda": "CUDA", "hip": "HIP", "oneapi": "ONEAPI"}
#: What ``--device`` accepts.
DEVICE_CHOICES: tuple[str, ...] = ("auto", *DEVICE_TYPES)
#: The order in which ``auto`` prefers GPU kinds (OptiX uses the RT cores CUDA leaves idle).
AUTO_ORDER: tuple[str, ...] = ("optix", "cuda", "hip", "oneapi")
#: Human names of the kinds, for messages.
KIND_NAMES: dict[str, str] = {"cpu": "CPU", "optix": "OptiX", "cuda": "CUDA", "hip": "HIP", "oneapi": "oneAPI"}


@dataclass(frozen=True)
class Device:
    """One device as Cycles lists it.

    Attributes
    ----------
    name : str
        Display name, e.g. ``"NVIDIA H100 80GB HBM3"``.
    type : str
        Cycles type: ``CPU``, ``CUDA``, ``OPTIX``, ``HIP``, ``ONEAPI`` (``METAL`` is ignored).
    id : str
        Cycles' stable device id (what the preferences select by).
    """

    name: str
    type: str
    id: str


@dataclass(frozen=True)
class DeviceChoice:
    """The devices one Cycles session renders on.

    Attributes
    ----------
    kind : str
        The resolved ``--device`` value (``cpu``, ``optix``, ``cuda``, ``hip``, ``oneapi``);
        this is what ``dataset.json`` records.
    devices : tuple of Device
        The GPUs to enable (all of ``kind``), or empty for the CPU.
    """

    kind: str
    devices: tuple[Device, ...] = ()

    @property
    def type(self) -> str:
        """Cycles compute device type (``CPU``, ``OPTIX``, ...)."""
        return DEVICE_TYPES[self.kind]

    @property
    def is_gpu(self) -> bool:
        return self.kind != "cpu"

    def pinned(self, worker: int) -> "DeviceChoice":
        """The choice for worker ``worker`` of several: one GPU each (round robin), CPU unchanged."""
        if not self.devices:
            return self
        return replace(self, devices=(self.devices[worker % len(self.devices)],))

    def describe(self) -> str:
        """One line for people: ``OptiX: NVIDIA H100 80GB HBM3`` or ``CPU``."""
        if not self.devices:
            return KIND_NAMES[self.kind]
        names = ", ".join(d.name for d in self.devices)
        return f"{KIND_NAMES[self.kind]}: {names}"


def check_device_flag(requested: str) -> str:
    """Normalise a ``--device`` value; unknown values are a :class:`UsageError`."""
    value = str(requested).strip().lower()
    if value not in DEVICE_CHOICES:
        raise UsageError(f"--device {requested!r}: expected one of {', '.join(DEVICE_CHOICES)}")
    return value


def select_device(requested: str, available: Iterable[Device]) -> DeviceChoice:
    """Resolve ``--device requested`` against the devices Cycles lists.

    Parameters
    ----------
    requested : str
        A ``--device`` value (see the module docstring).
    available : iterable of Device
        Every device Cycles found, of any type (the CPU may be omitted: it is always there).

    Returns
    -------
    DeviceChoice
        ``auto``: all GPUs of the first kind of :data:`AUTO_ORDER` present, else the CPU.

    Raises
    ------
    UsageError
        An unknown value, or a GPU kind asked for by name that is absent.
    """
    value = check_device_flag(requested)
    by_kind: dict[str, tuple[Device, ...]] = {
        kind: tuple(d for d in available if d.type == DEVICE_TYPES[kind]) for kind in AUTO_ORDER}
    if value == "cpu":
        return DeviceChoice("cpu")
    if value == "auto":
        for kind in AUTO_ORDER:
            if by_kind[kind]:
                return DeviceChoice(kind, by_kind[kind])
        return DeviceChoice("cpu")
    if not by_kind[value]:
        found = [k for k in AUTO_ORDER if by_kind[k]]
        others = f"; found {', '.join(KIND_NAMES[k] for k in found)}" if found else ""
        raise UsageError(f"--device {value}: no {KIND_NAMES[value]} GPU found on this machine{others} "
                         f"(use --device auto or cpu)")
    return DeviceChoice(value, by_kind[value])


def devices_from_cycles(entries: Sequence) -> list[Device]:
    """Cycles' ``(name, type, id, ...)`` tuples or preference entries (``.name``, ``.type``,
    ``.id``) -> :class:`Device` list."""
    out = []
    for entry in entries:
        if isinstance(entry, (tuple, list)):
            name, kind, ident = entry[0], entry[1], entry[2]
        else:
            name, kind, ident = entry.name, entry.type, entry.id
        out.append(Device(str(name), str(kind), str(ident)))
    return out
