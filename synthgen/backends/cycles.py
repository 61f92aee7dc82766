"""The Cycles backend: the only module of synthgen that imports ``bpy``.

Each frame is rendered twice:

1. RGB: path traced with the ``--quality`` settings (:mod:`synthgen.backends.quality`:
   samples, OpenImageDenoise with albedo and normal guides, bounces, adaptive
   threshold), Blackman-Harris filter, AgX view transform; on the chosen compute
   device (:mod:`synthgen.backends.devices`).
2. Ground truth: one sample per pixel with a 0.01 px box filter, no bounces,
   writing only the ``Depth`` (planar camera z) and ``Object Index`` passes, so
   every pixel is the single surface through its centre (no blending).  Always on
   the CPU, so labels are the same bytes whatever the device (GPU and CPU
   intersectors round differently): with a GPU device a child process with its own
   Blender renders them while the GPU renders RGB
   (:mod:`synthgen.backends.truth_process`).

Surfaces are procedural materials (:mod:`synthgen.backends.cycles_materials`: every
surface material name, randomised per sequence from the scene seed; colour from the
vertex colours).  The sequence's weather changes only the RGB: clouds and overcast light
in the world and the sun, wet surfaces and puddles in the shaders, and fog and rain
streaks added to the finished image with the depth of the same render
(:mod:`synthgen.backends.weather_post`); the ground-truth pass sees geometry only.

The scene is built once per sequence; people are animated by rewriting their
vertex positions (their topology never changes), and Cycles keeps its scene
between renders (persistent data), so a frame re-syncs only the people.

Motion blur (``--camera cctv``, :meth:`CyclesBackend.set_motion_blur`): the RGB render
integrates over the exposure, centred on the frame instant.  Each person mesh carries a
``velocity`` point attribute (world metres per second, one vector per vertex, set with the
frame's vertices), from which Cycles makes the vertex positions at the shutter's open and
close (``P -/+ velocity * shutter / 2``: deformation blur, limbs included); the scene's
``render.fps`` and ``render.motion_blur_shutter`` (in frames, ``shutter_s * fps``) set the
exposure.  The ground-truth pass is rendered with motion blur off after the people are
re-synced without motion, so its rays see the static frame-instant geometry only: labels are
the same bytes as without blur.
"""

from __future__ import annotations

import functools
import os
import shutil
import tempfile

import numpy as np

try:
    import bpy
    import mathutils
except ImportError as exc:  # pragma: no cover - exercised only without bpy
    raise ImportError(f"the cycles backend needs the bpy module (pip install bpy==5.0.1): {exc}") from exc

from synthgen.core import interrupts
from synthgen.core.console import native_output_silenced
from synthgen.core.labels import CLASS_IDS
from synthgen.backends import BackendError, RenderResult, RenderSettings
from synthgen.backends.cycles_materials import MaterialLibrary, build_sky, overcast, surface_look
from synthgen.backends.devices import Device, DeviceChoice, devices_from_cycles, select_device
from synthgen.backends.weather_post import SKY_DEPTH, apply_weather, frame_key, needs_weather
from synthgen.scene.weather import Weather

#: Background depth Cycles writes where a ray hits nothing.
_CYCLES_NO_HIT = 1e9

_quiet = native_output_silenced   # Blender prints "Saved: ..." and device probes from C


def _reset_blender() -> None:
    """Empty Blender (meshes, materials, images, render results) and give freed memory back to
    the OS, so resident memory stays flat over thousands of sequences."""
    import ctypes
    import gc

    with _quiet():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        bpy.data.orphans_purge(do_recursive=True)
    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)   # glibc keeps freed arenas mapped otherwise
    except (OSError, AttributeError):
        pass


#: Byte offsets in Blender 5.0's ``struct Global`` (``BKE_global.hh``): ``is_break``, which the
#: render loop polls (Esc, or Ctrl-C in Blender's own background mode), ``background`` and the
#: ``short debug_value`` that ``bpy.app.debug_value`` sets; the last two verify the layout.
_G_IS_BREAK, _G_BACKGROUND, _G_DEBUG_VALUE = 3104, 3105, 3112


def _elf_symbol(path: str, name: bytes) -> int:
    """The value (offset from the load address) of the symbol ``name`` in the ELF file ``path``'s
    full symbol table; raises ``LookupError``."""
    import struct

    with open(path, "rb") as f:
        head = f.read(64)
        if head[:4] != b"\x7fELF" or head[4] != 2:
            raise LookupError("not a 64-bit ELF file")
        shoff, = struct.unpack_from("<Q", head, 0x28)
        shentsize, shnum = struct.unpack_from("<HH", head, 0x3A)
        f.seek(shoff)
        raw = f.read(shentsize * shnum)
        sections = [struct.unpack_from("<IIQQQQIIQQ", raw, k * shentsize) for k in range(shnum)]
        symtab = next(s for s in sections if s[1] == 2)   # SHT_SYMTAB: local symbols too
        strtab = sections[symtab[6]]
        f.seek(symtab[4])
        symbols = np.frombuffer(f.read(symtab[5]), np.dtype([("name", "<u4"), ("info", "u1"), ("other", "u1"),
                                                              ("shndx", "<u2"), ("value", "<u8"), ("size", "<u8")]))
        f.seek(strtab[4])
        strings = np.frombuffer(f.read(strtab[5]), np.uint8)
    at = symbols["name"].astype(np.int64)
    match = (symbols["info"] & 0xF) == 1   # STT_OBJECT
    for k, byte in enumerate(name + b"\0"):
        match &= strings[np.minimum(at + k, len(strings) - 1)] == byte
    if not match.any():
        raise LookupError(f"no symbol {name.decode()}")
    return int(symbols["value"][np.flatnonzero(match)[0]])


@functools.lru_cache(maxsize=1)
def _break_flag():
    """Blender's ``G.is_break`` as a ctypes bool, or None where it cannot be found and verified.

    Setting it makes Cycles cancel the render in flight at its next progress check (between
    sample batches); ``bpy.ops.render.render`` then returns ``{'CANCELLED'}``.  Blender exposes
    no Python call for it, so the flag is found from the module's symbol table and checked
    against two fields Python can see before it is ever written.
    """
    import ctypes

    if tuple(bpy.app.version[:2]) != (5, 0):   # the offsets are those of Blender 5.0's struct
        return None
    try:
        maps = open("/proc/self/maps").read().splitlines()
        path = next(line.split()[5] for line in maps if line.rstrip().endswith("/bpy/__init__.so"))
        base = min(int(line.split()[0].split("-")[0], 16) for line in maps
                   if line.rstrip().endswith(path) and int(line.split()[2], 16) == 0)
        address = base + _elf_symbol(path, b"G")
        saved = bpy.app.debug_value
        bpy.app.debug_value = 12345
        seen = ctypes.c_short.from_address(address + _G_DEBUG_VALUE).value
        bpy.app.debug_value = saved
        if seen != 12345 or ctypes.c_bool.from_address(address + _G_BACKGROUND).value != bpy.app.background:
            return None
        return ctypes.c_bool.from_address(address + _G_IS_BREAK)
    except (OSError, StopIteration, LookupError, ValueError, IndexError):
        return None


def _request_break() -> None:
    """A breaker (:func:`synthgen.core.interrupts.add_breaker`): cancel the Cycles render in flight."""
    if _break_flag.cache_info().currsize:   # found by the backend, on the main thread (it touches bpy)
        flag = _break_flag()
        if flag is not None:
            flag.value = True


def _render_still() -> None:
    """``bpy.ops.render.render(write_still=True)``, stopping for an interrupt before and after it;
    a render cancelled by an interrupt (:func:`_request_break`) raises ``Interrupted``."""
    interrupts.check()
    result = bpy.ops.render.render(write_still=True)
    if "CANCELLED" in result:
        interrupts.check()
        raise BackendError("Cycles cancelled the render")
    interrupts.check()


#: A RAM-backed folder for the per-frame pass files, where there is one.
_SHM = "/dev/shm"


def _pass_folder(width: int, height: int) -> str | None:
    """Where the per-frame pass files go: RAM (``/dev/shm``) when it has room, else the default
    temporary folder.  Passes go through files because Blender gives Python no render-result
    pixels; a RAM folder makes the round trip a memory copy."""
    needed = 64 * width * height   # the ground-truth EXR (RGBA, depth, index in float32) and the PNG, twice over
    try:
        if os.access(_SHM, os.W_OK) and shutil.disk_usage(_SHM).free > needed:
            return _SHM
    except OSError:
        pass
    return None


#: Cycles' GPU device types, probed in this order.
_GPU_TYPES = ("OPTIX", "CUDA", "HIP", "ONEAPI")


def _cycles_preferences():
    return bpy.context.preferences.addons["cycles"].preferences


@functools.lru_cache(maxsize=1)
def available_devices() -> tuple[Device, ...]:
    """Every GPU Cycles can render on here, then the CPU (probed once per process).

    Blender prints about each GPU library it cannot load; that is silenced.
    """
    prefs = _cycles_preferences()
    found: list[Device] = []
    with _quiet():
        for kind in _GPU_TYPES:
            # the entries point into prefs.devices, which the next call may reallocate: copy now
            found += devices_from_cycles([e for e in prefs.get_devices_for_type(kind) if e.type == kind])
        found += devices_from_cycles([e for e in prefs.get_devices_for_type("CPU") if e.type == "CPU"])
    return tuple(found)


def probe_device(requested: str) -> DeviceChoice:
    """Resolve a ``--device`` value on this machine (see :func:`select_device`)."""
    return select_device(requested, available_devices())


def _use_device(s, choice: DeviceChoice | None) -> None:
    """Make scene ``s`` render on ``choice`` (None or the CPU: the CPU).

    A factory reset (every build) forgets the preferences, so this runs per build.
    """
    if choice is None or not choice.is_gpu:
        s.cycles.device = "CPU"
        return
    prefs = _cycles_preferences()
    prefs.compute_device_type = choice.type
    prefs.get_devices_for_type(choice.type)   # (re)creates the entries after a factory reset
    wanted = {d.id for d in choice.devices}
    for entry in prefs.devices:
        entry.use = entry.type == choice.type and entry.id in wanted
    if not any(entry.use for entry in prefs.devices):
        raise BackendError(f"--device {choice.kind}: {choice.describe()} is not available in this process")
    s.cycles.device = "GPU"
    s.cycles.denoising_use_gpu = True   # OIDN on the GPU too, where it supports it


def _set_mesh(mesh, vertices: np.ndarray, faces: np.ndarray) -> None:
    mesh.vertices.add(len(vertices))
    mesh.vertices.foreach_set("co", np.ascontiguousarray(vertices, dtype=np.float32).ravel())
    mesh.loops.add(faces.size)
    mesh.loops.foreach_set("vertex_index", np.ascontiguousarray(faces, dtype=np.int32).ravel())
    mesh.polygons.add(len(faces))
    mesh.polygons.foreach_set("loop_start", np.arange(0, faces.size, 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(len(faces), 3, dtype=np.int32))
    mesh.update()


def _set_colors(mesh, colors: np.ndarray) -> None:
    attr = mesh.color_attributes.new("Col", "BYTE_COLOR", "POINT")
    attr.data.foreach_set("color_srgb", (np.asarray(colors, dtype=np.float32) / 255.0).ravel())


#: The view-layer AOVs of the ``normal`` pass: world-space smooth shading normal and true
#: (geometric) normal of every surface.
NORMAL_AOVS = ("synthgen_normal", "synthgen_true_normal")


def _register_aovs(s, names) -> None:
    """Add the colour AOVs ``names`` to the view layer (once; a rebuilt scene keeps them)."""
    layer = s.view_layers[0]
    for name in names:
        if name not in layer.aovs:
            aov = layer.aovs.add()
            aov.name = name
            aov.type = "COLOR"


def _add_normal_aovs(s) -> None:
    """Write every material's shading normal (Geometry > Normal, never bent by a Bump node as
    Cycles' Normal pass is) and true normal (Geometry > True Normal) into :data:`NORMAL_AOVS`.

    Blender shades meshes without a ``sharp_face`` attribute smooth, static ones included; the
    pass takes the smooth normal on people only and the true normal elsewhere (a smooth
    normal averaged across a building's corner is no surface's normal)."""
    _register_aovs(s, NORMAL_AOVS)
    for nodes, links in _materials_without_aov(NORMAL_AOVS[0]):
        geometry = nodes.new("ShaderNodeNewGeometry")
        for name, socket in zip(NORMAL_AOVS, ("Normal", "True Normal")):
            out = nodes.new("ShaderNodeOutputAOV")
            out.aov_name = name
            links.new(geometry.outputs[socket], out.inputs["Color"])


def _materials_without_aov(aov_name: str):
    """``(nodes, links)`` of every node-tree material that has no AOV output named ``aov_name`` yet
    (a material shared by several meshes, or a second build, is wired once)."""
    for material in bpy.data.materials:
        if material.node_tree is None:
            continue
        nodes, links = material.node_tree.nodes, material.node_tree.links
        if not any(n.bl_idname == "ShaderNodeOutputAOV" and n.aov_name == aov_name for n in nodes):
            yield nodes, links


#: Person-mesh point attributes and view-layer AOVs of the ``motion`` pass: each vertex's world
#: displacement to the next and to the previous frame (0 on static meshes, which lack them).
MOTION_AOVS = ("synthgen_motion_fw", "synthgen_motion_bw")


def _add_motion_aovs(s, person_meshes) -> None:
    """Give every person mesh the :data:`MOTION_AOVS` point attributes (zero until :meth:`CyclesBackend.pose`
    sets them) and every material an Attribute node writing them into the AOVs of the same names:
    interpolated like the position at the hit, so the surface point's own displacement."""
    _register_aovs(s, MOTION_AOVS)
    for name in MOTION_AOVS:
        for mesh in person_meshes:
            if name not in mesh.attributes:
                mesh.attributes.new(name, "FLOAT_VECTOR", "POINT")
    for nodes, links in _materials_without_aov(MOTION_AOVS[0]):
        for name in MOTION_AOVS:
            attribute = nodes.new("ShaderNodeAttribute")
            attribute.attribute_type = "GEOMETRY"
            attribute.attribute_name = name
            out = nodes.new("ShaderNodeOutputAOV")
            out.aov_name = name
            links.new(attribute.outputs["Vector"], out.inputs["Color"])


class CyclesBackend:
    """Render scenes with Cycles (see the module docstring)."""

    #: Whether :meth:`render` makes the labels with Cycles (``cycles+raster`` rasterises them).
    cycles_ground_truth = True
    #: Private switch: False builds every surface as its plain generic material (benchmarks).
    _textured = True

    def __init__(self, settings: RenderSettings) -> None:
        self.settings = settings
        self.quality = settings.rgb_quality()
        self.tmp = tempfile.mkdtemp(prefix="synthgen-cycles-", dir=_pass_folder(settings.width, settings.height))
        self._truth = None   # the CPU ground-truth process, with a GPU device
        self._person_meshes: dict[int, object] = {}
        self._indoor = False
        self._index_instance = np.zeros(1, dtype=np.uint16)
        self._index_semantic = np.zeros(1, dtype=np.uint8)
        self._weather = Weather()
        self._frame_key = 0
        self._shutter_s: float | None = None   # motion blur of the RGB (set_motion_blur), None = sharp
        self._posed = None   # the people list last posed (the same list again is not re-uploaded)
        _break_flag()
        interrupts.add_breaker(_request_break)   # Ctrl-C cancels the render in flight

    # ------------------------------------------------------------------ build

    def build(self, scene, environment, people) -> None:
        """Build the Blender scene for one sequence (clears any previous one; no motion blur until
        :meth:`set_motion_blur`)."""
        self._person_meshes.clear()
        self._shutter_s = None
        self._posed = None
        _reset_blender()
        s = bpy.context.scene
        with _quiet():   # selecting Cycles probes for GPU libraries and prints about it
            self._configure(s)
        # indoor presets are lit by their own lamps: exposure and emission ignore the hour
        self._indoor = bool(scene.preset.indoor)
        period = "day" if self._indoor else scene.period
        weather = getattr(scene, "weather", None) or Weather()
        self._weather = Weather("clear", cloud_cover=0.0) if self._indoor else weather
        self._scene_seed = int(scene.seed)
        self._sun_elevation = float(scene.sun_elevation)
        self._K = np.asarray(scene.camera.K, dtype=float)
        self._frame_key = 0
        self._materials = MaterialLibrary(scene.seed, period, self._weather, textured=self._textured)
        instance, semantic = [0], [CLASS_IDS["sky"]]
        for k, part in enumerate(environment.parts):
            mesh = bpy.data.meshes.new(f"static{k}")
            _set_mesh(mesh, np.asarray(part.mesh.vertices), np.asarray(part.mesh.faces))
            _set_colors(mesh, np.asarray(part.mesh.visual.vertex_colors))
            mesh.materials.append(self._materials.get(surface_look(part.semantic, part.material)))
            obj = bpy.data.objects.new(f"static{k}_{part.semantic}", mesh)
            obj.pass_index = len(instance)
            s.collection.objects.link(obj)
            instance.append(0)
            semantic.append(CLASS_IDS[part.semantic])
        for person in people:
            mesh = bpy.data.meshes.new(f"person{person.id}")
            _set_mesh(mesh, person.vertices, person.faces)
            _set_colors(mesh, person.colors)
            for name in person.materials:
                mesh.materials.append(self._materials.get(name, static=False))
            mesh.polygons.foreach_set("material_index", person.face_materials.astype(np.int32))
            mesh.shade_smooth()
            obj = bpy.data.objects.new(f"person{person.id}", mesh)
            obj.pass_index = len(instance)
            s.collection.objects.link(obj)
            self._person_meshes[person.id] = mesh
            instance.append(person.id)
            semantic.append(CLASS_IDS["person"])
        self._index_instance = np.asarray(instance, dtype=np.uint16)
        self._index_semantic = np.asarray(semantic, dtype=np.uint8)
        self._camera(s, scene.camera)
        self._R = np.asarray(scene.camera.world_to_camera, dtype=np.float64)[:3, :3]
        if "normal" in self.settings.passes and self.cycles_ground_truth:
            _add_normal_aovs(s)
        if "motion" in self.settings.passes and self.cycles_ground_truth:
            _add_motion_aovs(s, self._person_meshes.values())
        self._world(s, scene)
        for k, light in enumerate(environment.lights):
            if light.night_only and scene.sun_elevation > 2.0:
                continue
            self._light(s, k, light)
        if scene.sun_elevation < 0.0 and not self._indoor:
            self._mast_light(s, scene.camera, scene.sun_elevation)
        if self.cycles_ground_truth and self.settings.device is not None and self.settings.device.is_gpu:
            if self._truth is None:
                from synthgen.backends.truth_process import GroundTruthProcess

                self._truth = GroundTruthProcess(self.settings)
            self._truth.build(scene, environment, people)

    def _configure(self, s) -> None:
        s.render.engine = "CYCLES"
        _use_device(s, self.settings.device)
        s.render.resolution_x = self.settings.width
        s.render.resolution_y = self.settings.height
        s.render.resolution_percentage = 100
        s.render.use_persistent_data = True
        if self.settings.threads:
            s.render.threads_mode = "FIXED"
            s.render.threads = self.settings.threads
        s.cycles.max_bounces = self.quality.max_bounces
        s.cycles.diffuse_bounces = self.quality.diffuse_bounces
        s.cycles.glossy_bounces = self.quality.glossy_bounces
        s.cycles.transmission_bounces = 0
        s.cycles.volume_bounces = 0
        s.cycles.transparent_max_bounces = 2
        s.cycles.sample_clamp_indirect = 5.0
        s.cycles.seed = 0  # fixed noise pattern: identical inputs give identical images
        s.view_settings.view_transform = "AgX"
        layer = s.view_layers[0]
        layer.use_pass_z = True
        layer.use_pass_object_index = True

    def _camera(self, s, camera) -> None:
        data = bpy.data.cameras.new("cctv")
        data.sensor_fit = "HORIZONTAL"
        data.clip_start = 0.05
        data.clip_end = 1e5
        obj = bpy.data.objects.new("cctv", data)
        s.collection.objects.link(obj)
        self._aim_camera(obj, camera)
        s.camera = obj

    @staticmethod
    def _aim_camera(obj, camera) -> None:
        obj.data.angle = np.radians(camera.hfov_deg)
        # OpenCV camera axes (x right, y down, z forward) -> Blender's (x right, y up, -z forward)
        flip = np.diag([1.0, -1.0, -1.0, 1.0])
        obj.matrix_world = mathutils.Matrix((camera.camera_to_world @ flip).tolist())

    def set_camera(self, scene) -> None:
        """Move the built scene's camera to ``scene.camera`` (another view of the same build:
        ``scene`` differs from the built one in its camera only).  The geometry, materials and
        Cycles' persistent data stay; the camera's night floodlight follows it."""
        s = bpy.context.scene
        self._K = np.asarray(scene.camera.K, dtype=float)
        self._R = np.asarray(scene.camera.world_to_camera, dtype=np.float64)[:3, :3]   # the normal pass rotates with it
        self._aim_camera(s.camera, scene.camera)
        mast = bpy.data.objects.get("mast")
        if mast is not None:
            self._aim_mast_light(mast, scene.camera, scene.sun_elevation)
        if self._truth is not None:
            self._truth.set_camera(scene)

    def _world(self, s, scene) -> None:
        world = bpy.data.worlds.new("sky")
        s.world = world
        elevation = scene.sun_elevation
        weather = self._weather
        build_sky(world, scene, weather, scene.seed)
        soft = overcast(weather)   # a closed cloud deck: the sun is weak and its shadows vanish
        if elevation > -1.0:
            from synthgen.core.timeofday import sun_direction_world

            sun = bpy.data.lights.new("sun", "SUN")
            # irradiance fades in through low elevations (atmospheric extinction)
            sun.energy = 4.0 * float(np.clip(np.sin(np.radians(elevation + 1.0)) * 2.5, 0.0, 1.0)) * (1.0 - 0.8 * soft)
            sun.angle = np.radians(0.53 + 60.0 * soft)
            warm = float(np.clip(1.0 - elevation / 25.0, 0.0, 1.0))
            sun.color = (1.0, 1.0 - 0.25 * warm, 1.0 - 0.55 * warm)
            obj = bpy.data.objects.new("sun", sun)
            direction = sun_direction_world(elevation, scene.sun_azimuth)
            obj.rotation_euler = mathutils.Vector((-direction).tolist()).to_track_quat("-Z", "Y").to_euler()
            s.collection.objects.link(obj)
        # exposure: twilight and night are darker scenes; CCTV auto-exposure brightens them
        s.view_settings.exposure = float(np.interp(elevation, [-12.0, -4.0, 2.0, 10.0], [1.6, 2.0, 0.8, -0.3]))
        s.view_settings.exposure += 0.5 * soft   # auto-exposure opens up under a grey sky
        if self._indoor:
            s.view_settings.exposure = 0.0
        s.view_settings.look = "AgX - Medium High Contrast"

    def _mast_light(self, s, camera, elevation: float) -> None:
        """CCTV cameras hang on lighting masts: a floodlight just above the camera at night."""
        data = bpy.data.lights.new("mast", "SPOT")
        data.color = (1.0, 0.9, 0.75)
        data.spot_blend = 0.6
        data.shadow_soft_size = 0.3
        obj = bpy.data.objects.new("mast", data)
        self._aim_mast_light(obj, camera, elevation)
        s.collection.objects.link(obj)

    @staticmethod
    def _aim_mast_light(obj, camera, elevation: float) -> None:
        height = float(camera.position[2])
        night = float(np.clip(-elevation / 8.0, 0.0, 1.0))
        obj.data.energy = (60.0 + 25.0 * height * height) * night
        obj.data.spot_size = np.radians(min(camera.hfov_deg + 30.0, 170.0))
        obj.location = tuple(float(x) for x in camera.position + np.array([0.0, 0.0, 0.6]))
        obj.rotation_euler = mathutils.Vector(camera.rotation[2].tolist()).to_track_quat("-Z", "Y").to_euler()

    def _light(self, s, k: int, light) -> None:
        kind = {"point": "POINT", "spot": "SPOT", "area": "AREA"}.get(light.kind, "POINT")
        data = bpy.data.lights.new(f"light{k}", kind)
        data.energy = float(light.power_w)
        data.color = tuple(float(c) for c in light.color[:3])
        if kind == "AREA":
            data.size = float(light.size_m)
        else:
            data.shadow_soft_size = float(light.size_m)
        if kind == "SPOT":
            data.spot_size = np.radians(light.spot_angle_deg)
            data.spot_blend = 0.3
        obj = bpy.data.objects.new(f"light{k}", data)
        obj.location = tuple(float(x) for x in light.position)
        direction = np.asarray(light.direction, dtype=float)
        obj.rotation_euler = mathutils.Vector(direction.tolist()).to_track_quat("-Z", "Y").to_euler()
        s.collection.objects.link(obj)

    # ------------------------------------------------------------------ motion blur

    #: Whether :meth:`render` takes per-vertex velocities and blurs the RGB over a shutter.
    renders_motion_blur = True

    def set_motion_blur(self, shutter_s: float | None, fps: float) -> None:
        """Blur the RGB of this sequence's renders over an exposure of ``shutter_s`` seconds
        centred on each frame instant (None or 0: sharp), for people moving with the velocities
        given to :meth:`render`; the labels are never blurred.  Call after :meth:`build`."""
        s = bpy.context.scene
        if not shutter_s or shutter_s <= 0:
            self._shutter_s = None
            s.render.use_motion_blur = False
            return
        self._shutter_s = float(shutter_s)
        # Cycles scales the velocity attribute by the shutter in frames over the scene's fps
        whole = max(1, int(round(fps)))
        s.render.fps = whole
        s.render.fps_base = whole / float(fps)
        s.render.motion_blur_shutter = self._shutter_s * float(fps)
        s.render.motion_blur_position = "CENTER"
        s.cycles.rolling_shutter_type = "NONE"
        for mesh in self._person_meshes.values():
            if "velocity" not in mesh.attributes:
                mesh.attributes.new("velocity", "FLOAT_VECTOR", "POINT")

    # ------------------------------------------------------------------ render

    def pose(self, people, velocities=None, motion=None) -> None:
        """Move the people to this frame's geometry (rewrites vertex positions only) and, under
        motion blur, their vertex velocities (m/s, one (V, 3) array per person; None = still);
        with the ``motion`` pass, ``motion`` is one ``(fw, bw)`` pair of (V, 3) world displacements
        (metres) to the next and the previous frame per person (None = still)."""
        blur = self._shutter_s is not None
        if people is self._posed and velocities is None and motion is None and not blur:
            return   # the same frame again (another view of it): no mesh update, Cycles syncs the camera only
        self._posed = people
        if needs_weather(self._weather):   # rain streaks are drawn per frame, keyed by the people's pose
            self._frame_key = frame_key(person.vertices for person in people)
        for k, person in enumerate(people):
            mesh = self._person_meshes[person.id]
            mesh.vertices.foreach_set("co", np.ascontiguousarray(person.vertices, dtype=np.float32).ravel())
            if blur:
                v = velocities[k] if velocities is not None else np.zeros(person.vertices.shape)
                mesh.attributes["velocity"].data.foreach_set("vector",
                                                              np.ascontiguousarray(v, dtype=np.float32).ravel())
            if MOTION_AOVS[0] in mesh.attributes:
                pair = motion[k] if motion is not None else (np.zeros(person.vertices.shape),) * 2
                for name, d in zip(MOTION_AOVS, pair):
                    mesh.attributes[name].data.foreach_set("vector", np.ascontiguousarray(d, dtype=np.float32).ravel())
            mesh.update()

    def render(self, people, velocities=None, motion=None) -> RenderResult:
        """Pose the people and render RGB (blurred over the shutter under :meth:`set_motion_blur`,
        with ``velocities`` and ``motion`` as in :meth:`pose`) and the sharp ground truth."""
        self.pose(people, velocities, motion)
        s = bpy.context.scene
        if self._truth is not None:
            self._truth.submit(people, motion)   # the CPU renders the labels while the GPU renders RGB
        with _quiet():   # Cycles probes GPU libraries (and logs about it) on first use of settings
            rgb = self._render_rgb(s)
            if self._truth is not None:
                depth, instance, semantic, extra = self._truth.result()
            else:
                self._without_motion(s)
                depth, instance, semantic, extra = self._render_ground_truth(s)
        return RenderResult(rgb=rgb, depth=depth, instance=instance, semantic=semantic, extra=extra)

    def _without_motion(self, s) -> None:
        """After a blurred RGB render: motion blur off, and the people re-synced, so Cycles drops
        their shutter positions and the next render sees only the frame-instant geometry."""
        if self._shutter_s is None:
            return
        s.render.use_motion_blur = False
        for mesh in self._person_meshes.values():
            mesh.update()

    def render_ground_truth(self, people, motion=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Pose the people and render only the ground truth, here: depth, instance, semantic and
        the extra passes (a dict, see :data:`synthgen.backends.EXTRA_PASSES`)."""
        self.pose(people, motion=motion)
        with _quiet():
            return self._render_ground_truth(bpy.context.scene)

    def render_rgb(self, people, velocities=None) -> np.ndarray:
        """Pose the people and path-trace only the RGB pass (blurred as in :meth:`render`)."""
        self.pose(people, velocities)
        with _quiet():
            return self._render_rgb(bpy.context.scene)

    def _render_rgb(self, s) -> np.ndarray:
        import cv2

        q = self.quality
        s.render.use_motion_blur = self._shutter_s is not None
        s.cycles.samples = q.samples
        # adaptive sampling needs tens of samples to estimate the noise it stops at
        s.cycles.use_adaptive_sampling = q.adaptive_threshold > 0 and q.samples > 8
        s.cycles.adaptive_threshold = q.adaptive_threshold if q.adaptive_threshold > 0 else 0.01
        s.cycles.use_denoising = q.denoise
        s.cycles.denoiser = "OPENIMAGEDENOISE"
        s.cycles.denoising_input_passes = q.denoising_input_passes
        s.cycles.denoising_prefilter = q.denoising_prefilter
        s.cycles.denoising_quality = q.denoising_quality
        s.cycles.pixel_filter_type = "BLACKMAN_HARRIS"
        s.cycles.filter_width = 1.5
        s.cycles.max_bounces = q.max_bounces
        settings = s.render.image_settings
        settings.media_type = "IMAGE"
        settings.file_format = "PNG"
        settings.color_mode = "RGB"
        settings.color_depth = "8"
        s.render.filepath = os.path.join(self.tmp, "rgb.png")
        _render_still()
        image = cv2.imread(s.render.filepath, cv2.IMREAD_COLOR)
        rgb = np.ascontiguousarray(image[..., ::-1])
        if needs_weather(self._weather):
            # fog and rain on the image, with the depth of this same render (the labels never see it)
            rgb = apply_weather(rgb, self._rgb_depth(s), self._K, self._weather, self._sun_elevation,
                                self._scene_seed, self._frame_key)
        return rgb

    def _rgb_depth(self, s) -> np.ndarray:
        """Planar depth of the last RGB render (its Z pass; >= 1e9 where nothing was hit)."""
        import OpenEXR

        settings = s.render.image_settings
        settings.media_type = "MULTI_LAYER_IMAGE"
        settings.color_depth = "32"
        settings.exr_codec = "NONE"
        path = os.path.join(self.tmp, "rgb_depth.exr")
        bpy.data.images["Render Result"].save_render(path, scene=s)
        with OpenEXR.File(path) as f:
            channels = {name: ch.pixels for part in f.parts for name, ch in part.channels.items()}
        depth = np.array(channels[f"{s.view_layers[0].name}.Depth.Z"], dtype=np.float32)
        return np.where(depth > 0, depth, SKY_DEPTH * 10).astype(np.float32)

    @staticmethod
    def _ground_truth_settings(s) -> None:
        s.render.use_motion_blur = False   # labels are the frame instant (set_motion_blur blurs RGB only)
        s.cycles.samples = 1
        s.cycles.use_adaptive_sampling = False
        s.cycles.use_denoising = False
        s.cycles.pixel_filter_type = "BOX"
        s.cycles.filter_width = 0.01   # the sample sits on the pixel centre
        s.cycles.max_bounces = 0
        settings = s.render.image_settings
        settings.media_type = "MULTI_LAYER_IMAGE"
        settings.color_depth = "32"
        settings.exr_codec = "NONE"   # read back at once from RAM: compressing only costs time

    def _render_ground_truth(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Depth (+inf = sky), instance, semantic and the extra passes from one unfiltered sample
        per pixel (rendered on this process's device: the CPU ground-truth process calls it)."""
        import OpenEXR

        self._ground_truth_settings(s)
        s.render.filepath = os.path.join(self.tmp, "gt.exr")
        _render_still()
        layer = s.view_layers[0].name
        with OpenEXR.File(s.render.filepath) as f:
            channels = {name: ch.pixels for part in f.parts for name, ch in part.channels.items()}
        depth = np.array(channels[f"{layer}.Depth.Z"], dtype=np.float32)
        index = np.rint(channels[f"{layer}.Object Index.X"]).astype(np.int64)
        sky = index <= 0
        depth = np.where(sky | (depth >= _CYCLES_NO_HIT), np.inf, depth).astype(np.float32)
        index = np.clip(index, 0, len(self._index_instance) - 1)
        instance = self._index_instance[index]
        extra = {}
        if "normal" in self.settings.passes:
            extra["normal"] = self._camera_normals(channels, layer, instance > 0, sky)
        if "motion" in self.settings.passes:
            extra["motion"] = np.concatenate([np.asarray(channels[f"{layer}.{name}"], dtype=np.float32)[..., :3]
                                              for name in MOTION_AOVS], axis=-1)
            extra["motion"][sky] = 0.0
        return depth, instance, self._index_semantic[index], extra

    def _camera_normals(self, channels: dict, layer: str, person: np.ndarray, sky: np.ndarray) -> np.ndarray:
        """(H, W, 3) float32 unit normals in OpenCV camera axes from the world-space normal AOVs
        (Cycles turns the normals of a back-facing hit towards the ray): the smooth shading
        normal on ``person`` pixels, the true normal elsewhere; 0 for ``sky``."""
        smooth, true = (np.asarray(channels[f"{layer}.{name}"], dtype=np.float64)[..., :3]   # OpenEXR groups R, G, B
                        for name in NORMAL_AOVS)
        cam = np.where(person[..., None], smooth, true) @ self._R.T
        length = np.linalg.norm(cam, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            cam = np.where(length > 0, cam / length, 0.0)
        cam[sky] = 0.0
        return cam.astype(np.float32)

    def close(self) -> None:
        """Clear Blender's data, stop the ground-truth process and remove the temporary folder."""
        if self._truth is not None:
            self._truth.close()
            self._truth = None
        self._person_meshes.clear()
        _reset_blender()
        shutil.rmtree(self.tmp, ignore_errors=True)
