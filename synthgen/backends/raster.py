"""The raster backend: OpenGL rasterisation in a headless pyrender context.

It renders the same triangles as the Cycles backend (the ``MeshPart`` lists of
:mod:`synthgen.scene.model`), in one pass, into a single-sample framebuffer with
three colour targets:

==========  =========  =====================================================
target      format     written
==========  =========  =====================================================
0           RGBA8      shaded preview colour (sRGB; vertex colour, sun, sky)
1           R32F       planar camera-z depth in metres, cleared to +inf
2           R32UI      ``instance | semantic << 16`` (flat, integer: no blending)
==========  =========  =====================================================

Why not pyrender's own ``Renderer.render``: it always draws into a 4x
multisampled framebuffer and resolves it with a linear blit (edge pixels of
ids would be blends of two ids), and its depth is linearised from a 24-bit
z-buffer (centimetres of error at 100 m).  So pyrender provides the headless
GL context (EGL, or OSMesa as a fallback: :mod:`pyrender.platforms`) and the
camera model, and this module draws with its own two small shaders:

* depth is the perspective-correctly interpolated camera-z of the surface
  (exact for planar triangles up to float32 rounding), not a z-buffer value;
* visibility uses a reversed, infinite-far float z-buffer
  (``glClipControl(ZERO_TO_ONE)``, ``DEPTH_COMPONENT32F``, ``GL_GREATER``),
  whose relative precision is ~1e-7 at every distance, so the 1 cm path
  patches on the ground never z-fight;
* the near plane is Cycles' ``clip_start`` (0.05 m), there is no far plane;
* the projection maps OpenCV pixel coordinates (pixel centres at integers)
  exactly: window x = u + 0.5, window y = v + 0.5 (the image is rendered
  "upside down" in GL terms so ``glReadPixels`` returns rows top-first, with
  no flip and no negative strides).

Cost (llvmpipe spends its time in triangle setup, not in draw calls or
vertex shading): all static geometry is one mesh, all people are one mesh
with per-vertex ids; per frame only the people's vertex positions are
uploaded (``glBufferSubData``) and only depth and labels (plus RGB when
asked) are read back.  Culling that changes no pixel: static triangles
outside the (static) view are dropped at build, people whose bounding box is
outside the view are skipped per frame (one ``glMultiDrawElements``), and
back faces are culled on closed, outward-wound components only
(:func:`closed_faces`); open surfaces are two-sided, as in Cycles.

``import synthgen`` never imports this module; it is imported by
:func:`synthgen.backends.get_backend` only.  ``PYOPENGL_PLATFORM`` is set
here (before PyOpenGL is imported) only when the environment leaves it unset:
``egl`` when libEGL is present, else ``osmesa`` when libOSMesa is.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os


def _pick_platform() -> str:
    if ctypes.util.find_library("EGL"):
        return "egl"
    if ctypes.util.find_library("OSMesa"):
        return "osmesa"
    return "egl"


if "PYOPENGL_PLATFORM" not in os.environ:
    os.environ["PYOPENGL_PLATFORM"] = _pick_platform()

import numpy as np  # noqa: E402

try:  # noqa: E402
    import pyrender  # noqa: F401  (imported for its platforms; see _create_context)
    from OpenGL import GL
except Exception as exc:  # pragma: no cover - exercised only without pyrender / GL libraries
    raise ImportError(
        f"the raster backend needs pyrender==0.1.45 with PyOpenGL>=3.1.7 and a headless GL library "
        f"(apt libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri, or libosmesa6 with PYOPENGL_PLATFORM=osmesa): "
        f"{type(exc).__name__}: {exc}") from exc

from synthgen.core.labels import CLASS_IDS  # noqa: E402
from synthgen.backends import RenderResult, RenderSettings  # noqa: E402
from synthgen.backends.weather_post import apply_weather, frame_key, needs_weather  # noqa: E402
from synthgen.scene.weather import Weather  # noqa: E402

#: Near clipping distance in metres (the Cycles camera's ``clip_start``).
NEAR = 0.05

_VERTEX_SHADER = """
#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 color;      // sRGB vertex colour; alpha = 1 for emissive
layout(location = 2) in uint label;      // instance | semantic << 16
layout(location = 3) in vec3 normal;      // world vertex normal of a smooth surface; 0 = flat
layout(location = 4) in vec3 motion_fw;   // world displacement to the next frame (0 = static)
layout(location = 5) in vec3 motion_bw;   // and to the previous one
uniform mat4 view;                        // world -> OpenCV camera axes
uniform mat4 projection;                  // OpenCV camera -> clip (reversed z, infinite far)
out float cam_z;
out vec3 world;
out vec4 albedo;
out vec3 cam_pos;
out vec3 cam_normal;
out vec3 displacement_fw;
out vec3 displacement_bw;
flat out uint vlabel;
void main() {
    displacement_fw = motion_fw;
    displacement_bw = motion_bw;
    vec4 cam = view * vec4(position, 1.0);
    cam_z = cam.z;
    cam_pos = cam.xyz;
    cam_normal = mat3(view) * normal;
    world = position;
    albedo = color;
    vlabel = label;
    gl_Position = projection * cam;
}
"""

_FRAGMENT_SHADER = """
#version 330 core
in float cam_z;
in vec3 world;
in vec4 albedo;
in vec3 cam_pos;
in vec3 cam_normal;
in vec3 displacement_fw;
in vec3 displacement_bw;
flat in uint vlabel;
#ifdef NORMAL
layout(location = 3) out vec4 out_normal;
#endif
#ifdef MOTION
layout(location = 4) out vec4 out_motion_fw;
layout(location = 5) out vec4 out_motion_bw;
#endif
#ifdef SHADE
layout(location = 0) out vec4 out_rgb;
uniform vec3 eye;
uniform vec3 sun_dir;       // towards the sun
uniform vec3 sun_rgb;       // linear irradiance (0 at night)
uniform vec3 sky_rgb;       // linear ambient from above
uniform vec3 ground_rgb;    // linear ambient from below
uniform float head_power;   // floodlight at the camera (night)
uniform float exposure;
uniform float emission;
vec3 to_linear(vec3 c) { return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c)); }
vec3 to_srgb(vec3 c) { return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c)); }
#endif
layout(location = 1) out float out_depth;
layout(location = 2) out uint out_label;
void main() {
    out_depth = cam_z;
    out_label = vlabel;
#ifdef NORMAL
    // flat surfaces: the plane's normal from screen derivatives, turned towards the camera;
    // smooth ones (people): the interpolated vertex normal, flipped on a back face (as Cycles does)
    vec3 surface_n = normalize(cross(dFdx(cam_pos), dFdy(cam_pos)));
    if (dot(surface_n, cam_pos) > 0.0) surface_n = -surface_n;
    if (dot(cam_normal, cam_normal) > 1e-12) surface_n = normalize(gl_FrontFacing ? cam_normal : -cam_normal);
    out_normal = vec4(surface_n, 0.0);
#endif
#ifdef MOTION
    out_motion_fw = vec4(displacement_fw, 0.0);
    out_motion_bw = vec4(displacement_bw, 0.0);
#endif
#ifdef SHADE
    vec3 to_eye = eye - world;
    float dist = length(to_eye);
    to_eye /= dist;
    // faceted normal from screen derivatives, turned towards the camera (two-sided)
    vec3 n = normalize(cross(dFdx(world), dFdy(world)));
    if (dot(n, to_eye) < 0.0) n = -n;
    vec3 base = to_linear(albedo.rgb);
    vec3 light = mix(ground_rgb, sky_rgb, 0.5 + 0.5 * n.z) + sun_rgb * max(dot(n, sun_dir), 0.0)
               + vec3(1.0, 0.9, 0.75) * head_power * max(dot(n, to_eye), 0.0) / max(dist * dist, 1.0);
    vec3 c = base * light * exposure + base * emission * albedo.a;
    c = c / (1.0 + 0.15 * c);   // gentle shoulder
    out_rgb = vec4(to_srgb(clamp(c, 0.0, 1.0)), 1.0);
#endif
}
"""


def opencv_projection(K: np.ndarray, width: int, height: int, near: float = NEAR) -> np.ndarray:
    """(4, 4) clip matrix from OpenCV camera axes (x right, y down, z forward).

    Window coordinates come out as ``(u + 0.5, v + 0.5)`` for the OpenCV pixel
    ``(u, v)`` (GL samples pixel ``j`` at ``j + 0.5``), so GL row ``j`` is
    image row ``j``.  Depth is reversed and has no far plane: with
    ``glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)`` the window depth is
    ``near / z`` (1 at the near plane, 0 at infinity).

    For comparison, pyrender's own :class:`pyrender.IntrinsicsCamera` (y-up GL
    axes, image flipped on read-back) matches OpenCV ``K`` when given
    ``cx + 0.5`` and ``cy + 0.5`` (not ``cx``, ``cy``, nor ``H - cy``).
    """
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    P = np.zeros((4, 4))
    P[0, 0] = 2.0 * fx / width
    P[0, 2] = 2.0 * (cx + 0.5) / width - 1.0
    P[1, 1] = 2.0 * fy / height
    P[1, 2] = 2.0 * (cy + 0.5) / height - 1.0
    P[2, 3] = near
    P[3, 2] = 1.0
    return P


def _create_context(width: int, height: int):
    """A headless GL context made current, from pyrender's platforms (as ``OffscreenRenderer`` does)."""
    name = os.environ.get("PYOPENGL_PLATFORM", "egl")
    try:
        if name == "egl":
            from pyrender.platforms import egl

            device = egl.get_device_by_index(int(os.environ.get("EGL_DEVICE_ID", "0")))
            platform = egl.EGLPlatform(width, height, device=device)
        elif name == "osmesa":
            from pyrender.platforms.osmesa import OSMesaPlatform

            platform = OSMesaPlatform(width, height)
        else:
            raise ValueError(f"PYOPENGL_PLATFORM={name!r}: the raster backend needs 'egl' or 'osmesa'")
        platform.init_context()
        # pyrender's delete_context (also run by the platform's __del__) terminates the process-wide
        # EGL display under every other context: destroy only this one
        platform.delete_context = lambda: _delete_context(platform)
        platform.make_current()
    except Exception as exc:
        raise RuntimeError(f"raster backend: cannot create a headless OpenGL context with "
                           f"PYOPENGL_PLATFORM={name}: {type(exc).__name__}: {exc}") from exc
    return platform


def _delete_context(platform) -> None:
    """Destroy ``platform``'s context only.

    pyrender's ``EGLPlatform.delete_context`` also calls ``eglTerminate`` on the
    display, which EGL shares between every context of the process: it would
    kill the other raster backends (and the ``cycles+raster`` one) still open.
    """
    if os.environ.get("PYOPENGL_PLATFORM") == "egl":
        from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglDestroyContext, eglMakeCurrent

        display, context = platform._egl_display, platform._egl_context
        if display is not None and context is not None:
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)
            eglDestroyContext(display, context)
        platform._egl_context = None
        platform._egl_display = None
    else:
        type(platform).delete_context(platform)


def _clip_control():
    """``glClipControl`` (GL 4.5 core, or ARB_clip_control: PyOpenGL finds only the latter under OSMesa)."""
    if bool(GL.glClipControl):
        return GL.glClipControl
    from OpenGL.GL.ARB.clip_control import glClipControl

    if not bool(glClipControl):
        raise RuntimeError("raster backend: the GL context lacks glClipControl (GL 4.5 / ARB_clip_control)")
    return glClipControl


def _compile(defines: str) -> int:
    def shader(kind, source):
        source = source.replace("#version 330 core", "#version 330 core\n" + defines, 1)
        sh = GL.glCreateShader(kind)
        GL.glShaderSource(sh, source)
        GL.glCompileShader(sh)
        if not GL.glGetShaderiv(sh, GL.GL_COMPILE_STATUS):
            raise RuntimeError(f"raster backend: shader compile failed: {GL.glGetShaderInfoLog(sh)}")
        return sh

    vs, fs = shader(GL.GL_VERTEX_SHADER, _VERTEX_SHADER), shader(GL.GL_FRAGMENT_SHADER, _FRAGMENT_SHADER)
    program = GL.glCreateProgram()
    GL.glAttachShader(program, vs)
    GL.glAttachShader(program, fs)
    GL.glLinkProgram(program)
    if not GL.glGetProgramiv(program, GL.GL_LINK_STATUS):
        raise RuntimeError(f"raster backend: shader link failed: {GL.glGetProgramInfoLog(program)}")
    GL.glDeleteShader(vs)
    GL.glDeleteShader(fs)
    return program


class _Mesh:
    """One VAO: positions (float32), colours (RGBA8), labels (uint32), smooth vertex normals
    (float32; 0 = flat: the ``normal`` pass takes the plane's), triangle indices (uint32).

    The triangles are stored in two blocks, ``closed`` then ``open`` (see
    :func:`closed_faces`); the closed block is drawn with back-face culling.
    """

    def __init__(self, positions: np.ndarray, colors: np.ndarray, labels: np.ndarray, faces: np.ndarray,
                 n_closed: int, dynamic: bool) -> None:
        self.n_closed, self.n_faces = int(n_closed), len(faces)
        self.vao = GL.glGenVertexArrays(1)
        GL.glBindVertexArray(self.vao)
        self.buffers = list(GL.glGenBuffers(7))
        usage = GL.GL_DYNAMIC_DRAW if dynamic else GL.GL_STATIC_DRAW
        zeros = np.zeros_like(positions, dtype=np.float32)
        specs = [(positions, 0, 3, GL.GL_FLOAT, usage), (colors, 1, 4, GL.GL_UNSIGNED_BYTE, GL.GL_STATIC_DRAW),
                 (labels, 2, 1, GL.GL_UNSIGNED_INT, GL.GL_STATIC_DRAW), (zeros, 3, 3, GL.GL_FLOAT, usage),
                 (zeros, 4, 3, GL.GL_FLOAT, usage), (zeros, 5, 3, GL.GL_FLOAT, usage)]
        for buf, (data, loc, size, kind, use) in zip(self.buffers, specs):
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, buf)
            GL.glBufferData(GL.GL_ARRAY_BUFFER, max(data.nbytes, 4), data if data.size else None, use)
            GL.glEnableVertexAttribArray(loc)
            if kind == GL.GL_UNSIGNED_INT:
                GL.glVertexAttribIPointer(loc, size, kind, 0, None)
            else:
                GL.glVertexAttribPointer(loc, size, kind, kind == GL.GL_UNSIGNED_BYTE, 0, None)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self.buffers[6])
        GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, max(faces.nbytes, 4), faces if faces.size else None,
                        GL.GL_STATIC_DRAW)
        GL.glBindVertexArray(0)

    def update_positions(self, positions: np.ndarray) -> None:
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.buffers[0])
        GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, positions.nbytes, positions)

    def update_attribute(self, location: int, values: np.ndarray) -> None:
        """Rewrite the per-vertex float attribute at ``location`` (3: normals, 4, 5: motion)."""
        values = np.ascontiguousarray(values, dtype=np.float32)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.buffers[location])
        GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, values.nbytes, values)

    def draw(self, ranges: np.ndarray | None = None, cull: bool = True) -> None:
        """Draw all triangles, or only the face ranges ``(K, 2)`` [first, end) (one multi-draw per block);
        ``cull=False`` draws everything two-sided."""
        if ranges is None:
            ranges = np.array([[0, self.n_closed], [self.n_closed, self.n_faces]])
        ranges = ranges[ranges[:, 1] > ranges[:, 0]]
        GL.glBindVertexArray(self.vao)
        for closed in (True, False):
            block = ranges[(ranges[:, 0] < self.n_closed) == closed]
            if not len(block):
                continue
            if closed and cull:
                GL.glEnable(GL.GL_CULL_FACE)
            else:
                GL.glDisable(GL.GL_CULL_FACE)
            if len(block) == 1:
                first, end = (int(x) for x in block[0])
                GL.glDrawElements(GL.GL_TRIANGLES, 3 * (end - first), GL.GL_UNSIGNED_INT,
                                  ctypes.c_void_p(12 * first))
            else:
                counts = np.ascontiguousarray(3 * (block[:, 1] - block[:, 0]), dtype=np.int32)
                offsets = (ctypes.c_void_p * len(block))(*(int(x) * 12 for x in block[:, 0]))
                GL.glMultiDrawElements(GL.GL_TRIANGLES, counts, GL.GL_UNSIGNED_INT, offsets, len(block))
        GL.glDisable(GL.GL_CULL_FACE)

    def delete(self) -> None:
        GL.glDeleteBuffers(len(self.buffers), self.buffers)
        GL.glDeleteVertexArrays(1, [self.vao])


def closed_faces(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F,) bool: the face lies on a closed, consistently wound, outward-facing connected component.

    The back faces of such a component are always hidden behind its own front
    faces, so culling them changes no pixel; open surfaces (the ground,
    fabric sheets, hair shells, cap brims) are drawn two-sided, as Cycles does.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    faces = np.asarray(faces, dtype=np.int64)
    n_vertices, n_faces = len(vertices), len(faces)
    if n_faces == 0:
        return np.zeros(0, dtype=bool)
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])   # face k -> rows k, F+k, 2F+k
    graph = coo_matrix((np.ones(len(edges), dtype=np.int8), (edges[:, 0], edges[:, 1])),
                       shape=(n_vertices, n_vertices))
    n_comp, vertex_comp = connected_components(graph, directed=False)
    comp = vertex_comp[faces[:, 0]]
    key = edges[:, 0] * n_vertices + edges[:, 1]
    reverse = edges[:, 1] * n_vertices + edges[:, 0]
    unique, counts = np.unique(key, return_counts=True)
    duplicated = counts[np.searchsorted(unique, key)] != 1
    at = np.minimum(np.searchsorted(unique, reverse), len(unique) - 1)
    bad = (duplicated | (unique[at] != reverse)).reshape(3, n_faces).any(axis=0)
    v = np.asarray(vertices, dtype=np.float64)
    volume = np.einsum("ij,ij->i", v[faces[:, 0]], np.cross(v[faces[:, 1]], v[faces[:, 2]]))
    ok = (np.bincount(comp, weights=bad, minlength=n_comp) == 0) & \
         (np.bincount(comp, weights=volume, minlength=n_comp) > 0)
    return ok[comp]


def smooth_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V, 3) float32 unit vertex normals weighted by corner angle (Blender's smooth shading).

    ``vertices`` (V, 3) float, ``faces`` (F, 3) int (counter-clockwise = outward); a vertex on no
    face (or only on degenerate ones) gets 0.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    p0, p1, p2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    face_n = np.cross(p1 - p0, p2 - p0)
    length = np.linalg.norm(face_n, axis=1, keepdims=True)
    face_n = np.divide(face_n, length, out=np.zeros_like(face_n), where=length > 0)
    weights = []
    for a, b, c in ((p0, p1, p2), (p1, p2, p0), (p2, p0, p1)):
        e1, e2 = b - a, c - a
        cos = np.einsum("ij,ij->i", e1, e2) / np.maximum(np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1),
                                                         1e-30)
        weights.append(face_n * np.arccos(np.clip(cos, -1.0, 1.0))[:, None])
    index, weights = f.T.ravel(), np.concatenate(weights)
    out = np.stack([np.bincount(index, weights=weights[:, c], minlength=len(v)) for c in range(3)], axis=1)
    length = np.linalg.norm(out, axis=1, keepdims=True)
    return np.divide(out, length, out=np.zeros_like(out), where=length > 0).astype(np.float32)


def _empty():
    return (np.zeros((0, 3), np.float32), np.zeros((0, 4), np.uint8), np.zeros(0, np.uint32),
            np.zeros((0, 3), np.uint32))


def _outcodes(points: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """(N,) uint8 bit mask of the clip planes (left, right, bottom, top, near) each world point lies outside."""
    c = points @ clip[:3, :3].T + clip[:3, 3]
    x, y, w = c[:, 0], c[:, 1], points @ clip[3, :3] + clip[3, 3]
    z = c[:, 2]
    codes = ((x < -w).astype(np.uint8) | ((x > w).astype(np.uint8) << 1) | ((y < -w).astype(np.uint8) << 2)
             | ((y > w).astype(np.uint8) << 3) | ((z > w).astype(np.uint8) << 4))
    return codes


def _lighting(scene) -> dict:
    """Uniforms of the preview shading from the scene's sun and period (linear RGB)."""
    from synthgen.core.timeofday import sun_direction_world

    elevation = float(scene.sun_elevation)
    day = float(np.clip((elevation + 4.0) / 14.0, 0.0, 1.0))          # 0 below -4 deg, 1 above 10 deg
    warm = float(np.clip(1.0 - elevation / 25.0, 0.0, 1.0))
    sun = 2.2 * float(np.clip(np.sin(np.radians(elevation + 1.0)) * 2.5, 0.0, 1.0))
    sun_rgb = sun * np.array([1.0, 1.0 - 0.25 * warm, 1.0 - 0.55 * warm])
    sky_day, sky_night = np.array([0.32, 0.45, 0.70]), np.array([0.010, 0.014, 0.030])
    sky = sky_night + (sky_day - sky_night) * day
    night = float(np.clip(-elevation / 8.0, 0.0, 1.0))
    height = float(scene.camera.position[2])
    return {
        "eye": np.asarray(scene.camera.position, dtype=np.float32),
        "sun_dir": sun_direction_world(elevation, float(scene.sun_azimuth)).astype(np.float32),
        "sun_rgb": sun_rgb.astype(np.float32),
        "sky_rgb": (0.9 * sky).astype(np.float32),
        "ground_rgb": (0.35 * sky).astype(np.float32),
        "head_power": np.float32(night * (2.0 + 0.6 * height * height)),
        "exposure": np.float32(1.0 + 0.6 * night),
        "emission": np.float32(1.5 if scene.period == "day" else 3.0),
        # background: the sky's colour as seen (sRGB of the linear sky, brighter near the horizon)
        "background": _srgb(np.clip(sky * (1.35 + 0.8 * night), 0.0, 1.0)),
    }


def _srgb(linear: np.ndarray) -> np.ndarray:
    linear = np.asarray(linear, dtype=float)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)


class RasterBackend:
    """Rasterise scenes with OpenGL (see the module docstring).

    Parameters
    ----------
    settings : RenderSettings
        ``width``/``height`` are used; ``samples`` is ignored; ``threads`` sets
        llvmpipe's ``LP_NUM_THREADS`` when unset (effective for the first context
        of the process only).
    rgb : bool
        Also shade the RGB preview; ``False`` renders ground truth only and
        returns a black ``rgb`` (used by the ``cycles+raster`` backend).
    cull : bool
        Skip people outside the view and cull back faces of closed surfaces.
        Both change no pixel (the tests check it); ``False`` draws every
        triangle two-sided, for testing.  Static triangles outside the view
        are always dropped at :meth:`build`.
    """

    def __init__(self, settings: RenderSettings, rgb: bool = True, cull: bool = True) -> None:
        self.settings = settings
        self.with_rgb = rgb
        self.cull = cull
        w, h = settings.width, settings.height
        if settings.threads and "LP_NUM_THREADS" not in os.environ:
            os.environ["LP_NUM_THREADS"] = str(settings.threads)   # read by llvmpipe when it starts
        self._platform = _create_context(w, h)
        self._normals = "normal" in settings.passes
        self._motion = "motion" in settings.passes
        extra = ("#define NORMAL 1\n" if self._normals else "") + ("#define MOTION 1\n" if self._motion else "")
        self._programs = {"shade": _compile(extra + "#define SHADE 1"), "truth": _compile(extra)}
        self._fbo, self._rbos = self._framebuffer(w, h)
        self._static: _Mesh | None = None
        self._static_source = None   # the whole static mesh, culled again per view (set_camera)
        self._people: _Mesh | None = None
        self._slots: dict[int, tuple[int, int]] = {}
        self._positions = np.zeros((0, 3), dtype=np.float32)
        self._uniforms: dict = {}

    # ------------------------------------------------------------------ GL setup

    def _framebuffer(self, w: int, h: int):
        fbo = GL.glGenFramebuffers(1)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
        rbos = list(GL.glGenRenderbuffers(7))
        formats = [GL.GL_RGBA8, GL.GL_R32F, GL.GL_R32UI, GL.GL_RGBA32F, GL.GL_RGBA32F, GL.GL_RGBA32F]
        for k, (rbo, fmt) in enumerate(zip(rbos, formats)):
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rbo)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, fmt, w, h)   # single sample: no MSAA
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0 + k, GL.GL_RENDERBUFFER, rbo)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rbos[6])
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT32F, w, h)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, rbos[6])
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"raster backend: framebuffer incomplete (status {status:#x})")
        return fbo, rbos

    # ------------------------------------------------------------------ build

    def build(self, scene, environment, people) -> None:
        """Upload the static scene (one mesh, frustum-culled for the camera; :meth:`set_camera`
        culls it again for another view) and
        frame 0's people (one mesh, with per-vertex ids)."""
        self._platform.make_current()
        for mesh in (self._static, self._people):
            if mesh is not None:
                mesh.delete()
        self._weather = getattr(scene, "weather", None) or Weather()
        self._aim(scene)

        # static: every part in one mesh; triangles entirely outside the (fixed) view are dropped
        positions, colors, labels, faces, closed, offset = [], [], [], [], [], 0
        for part in environment.parts:
            v = np.asarray(part.mesh.vertices, dtype=np.float64)
            f = np.asarray(part.mesh.faces, dtype=np.int64)
            c = np.array(part.mesh.visual.vertex_colors, dtype=np.uint8).reshape(-1, 4)
            c[:, 3] = 255 if part.material == "emissive" else 0
            positions.append(v)
            colors.append(c)
            labels.append(np.full(len(v), CLASS_IDS[part.semantic] << 16, dtype=np.uint32))
            faces.append(f + offset)
            closed.append(closed_faces(v, f))
            offset += len(v)
        self._static_source = None
        if positions:
            self._static_source = (np.concatenate(positions), np.concatenate(colors), np.concatenate(labels),
                                   np.concatenate(faces), np.concatenate(closed))
        self._upload_static()

        # people: one mesh, faces ordered [closed faces of person 1..N, open faces of person 1..N]
        self._slots = {}
        if people:
            counts_v = np.array([len(p.vertices) for p in people])
            counts_f = np.array([len(p.faces) for p in people])
            starts_v = np.concatenate([[0], np.cumsum(counts_v)[:-1]])
            for person, o, n in zip(people, starts_v, counts_v):
                self._slots[int(person.id)] = (int(o), int(n))
            v = np.concatenate([np.asarray(p.vertices, dtype=np.float64) for p in people])
            f = np.concatenate([np.asarray(p.faces, dtype=np.int64) + o for p, o in zip(people, starts_v)])
            c = np.concatenate([np.array(p.colors, dtype=np.uint8).reshape(-1, 4) for p in people])
            c[:, 3] = 0
            person_label = CLASS_IDS["person"] << 16
            lab = np.repeat(np.array([person_label | int(p.id) for p in people], dtype=np.uint32), counts_v)
            closed_mask = closed_faces(v, f)
            owner = np.repeat(np.arange(len(people)), counts_f)
            order = np.argsort(~closed_mask, kind="stable")
            n_closed = int(closed_mask.sum())
            per_closed = np.bincount(owner[closed_mask], minlength=len(people))
            per_open = counts_f - per_closed
            c_end = np.cumsum(per_closed)
            o_end = n_closed + np.cumsum(per_open)
            # (2P, 2) face ranges [first, end): person k's closed block at 2k, open block at 2k + 1
            self._ranges = np.stack([np.stack([c_end - per_closed, c_end], 1),
                                     np.stack([o_end - per_open, o_end], 1)], 1).reshape(-1, 2)
            self._vertex_starts = starts_v
            self._positions = np.ascontiguousarray(v, dtype=np.float32)
            self._people_faces = f
            self._people = _Mesh(self._positions, c, lab, f[order].astype(np.uint32), n_closed, dynamic=True)
        else:
            self._ranges = np.zeros((0, 2), dtype=np.int64)
            self._vertex_starts = np.zeros(0, dtype=np.int64)
            self._positions = np.zeros((0, 3), dtype=np.float32)
            self._people_faces = np.zeros((0, 3), dtype=np.int64)
            self._people = _Mesh(*_empty(), 0, dynamic=True)

    def _aim(self, scene) -> None:
        """The camera's matrices, lighting uniforms and weather inputs from ``scene.camera``."""
        cam = scene.camera
        w, h = self.settings.width, self.settings.height
        if (cam.width, cam.height) != (w, h):
            raise ValueError(f"raster backend: camera is {cam.width}x{cam.height}, settings are {w}x{h}")
        projection = opencv_projection(cam.K, w, h)
        self._clip = projection @ cam.world_to_camera
        self._view = np.ascontiguousarray(cam.world_to_camera.T, dtype=np.float32)   # column-major for GL
        self._projection = np.ascontiguousarray(projection.T, dtype=np.float32)
        self._uniforms = _lighting(scene)
        self._air = (np.asarray(cam.K, dtype=float), float(scene.sun_elevation), int(scene.seed))

    def _upload_static(self) -> None:
        """Upload the static mesh, less the triangles entirely outside the current view."""
        if self._static_source is None:
            self._static = _Mesh(*_empty(), 0, dynamic=False)
            return
        v, colors, labels, f, closed_mask = self._static_source
        codes = _outcodes(v, self._clip)
        inside = (codes[f[:, 0]] & codes[f[:, 1]] & codes[f[:, 2]]) == 0
        f = np.concatenate([f[inside & closed_mask], f[inside & ~closed_mask]])
        n_closed = int((inside & closed_mask).sum())
        self._static = _Mesh(v.astype(np.float32), colors, labels, f.astype(np.uint32), n_closed, dynamic=False)

    def set_camera(self, scene) -> None:
        """Look at the built scene from ``scene.camera`` (another view of the same build): the
        static triangles are culled again for the new view; the people stay uploaded."""
        self._platform.make_current()
        self._aim(scene)
        if self._static is not None:
            self._static.delete()
        self._upload_static()

    def _visible_ranges(self) -> np.ndarray:
        """Face ranges of the people whose bounding box touches the view, adjacent ones merged."""
        if not len(self._vertex_starts):
            return self._ranges
        lo = np.minimum.reduceat(self._positions, self._vertex_starts, axis=0).astype(np.float64)
        hi = np.maximum.reduceat(self._positions, self._vertex_starts, axis=0).astype(np.float64)
        corners = np.stack([np.where(np.array([(k >> a) & 1 for a in range(3)], bool), hi, lo)
                            for k in range(8)], 1)                                      # (P, 8, 3)
        codes = _outcodes(corners.reshape(-1, 3), self._clip).reshape(-1, 8)
        visible = np.bitwise_and.reduce(codes, axis=1) == 0
        ranges = self._ranges[np.repeat(visible, 2)]
        # closed blocks come first in the index buffer, so sort by start and merge touching ranges
        ranges = ranges[np.argsort(ranges[:, 0], kind="stable")]
        ranges = ranges[ranges[:, 1] > ranges[:, 0]]
        if len(ranges) > 1:
            new_run = np.concatenate([[True], ranges[1:, 0] != ranges[:-1, 1]])
            firsts = ranges[new_run, 0]
            ends = ranges[np.concatenate([new_run[1:], [True]]), 1]
            ranges = np.stack([firsts, ends], 1)
        return ranges

    # ------------------------------------------------------------------ render

    def _upload_motion(self, people, motion) -> None:
        """The people's vertex displacements to the next and previous frame (``motion``: one
        ``(fw, bw)`` pair of (V, 3) arrays per person, None = still) into attributes 4 and 5."""
        for k, location in enumerate((4, 5)):
            values = np.zeros_like(self._positions)
            if motion is not None:
                for person, pair in zip(people, motion):
                    offset, n = self._slots[int(person.id)]
                    values[offset:offset + n] = pair[k]
            self._people.update_attribute(location, values)

    def render(self, people, motion=None) -> RenderResult:
        """Move the people (one vertex-buffer upload) and draw the frame; ``motion`` as in
        :meth:`synthgen.backends.cycles.CyclesBackend.pose` (with the ``motion`` pass)."""
        if self._static is None:
            raise RuntimeError("raster backend: render() before build()")
        self._platform.make_current()
        if people:
            for person in people:
                offset, n = self._slots[int(person.id)]
                if len(person.vertices) != n:
                    raise ValueError(f"person {person.id}: {len(person.vertices)} vertices, built with {n}")
                self._positions[offset:offset + n] = person.vertices
            self._people.update_positions(self._positions)
            if self._normals:
                self._people.update_attribute(3, smooth_normals(self._positions, self._people_faces))
            if self._motion:
                self._upload_motion(people, motion)
        result = self._draw()
        if self.with_rgb and needs_weather(self._weather):
            # the same fog and rain streaks as the Cycles image (weather_post), on the RGB only
            K, elevation, seed = self._air
            key = frame_key(person.vertices for person in people) if people else 0
            result.rgb = apply_weather(result.rgb, result.depth, K, self._weather, elevation, seed, key)
        return result

    def _draw(self) -> RenderResult:
        w, h = self.settings.width, self.settings.height
        shade = self.with_rgb
        program = self._programs["shade" if shade else "truth"]
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self._fbo)
        GL.glViewport(0, 0, w, h)
        GL.glDisable(GL.GL_MULTISAMPLE)
        GL.glDisable(GL.GL_BLEND)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glDisable(GL.GL_DITHER)
        GL.glDisable(GL.GL_FRAMEBUFFER_SRGB)
        _clip_control()(GL.GL_LOWER_LEFT, GL.GL_ZERO_TO_ONE)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_GREATER)
        GL.glDepthMask(GL.GL_TRUE)
        targets = [GL.GL_COLOR_ATTACHMENT0 if shade else GL.GL_NONE, GL.GL_COLOR_ATTACHMENT1, GL.GL_COLOR_ATTACHMENT2,
                   GL.GL_COLOR_ATTACHMENT3 if self._normals else GL.GL_NONE,
                   GL.GL_COLOR_ATTACHMENT4 if self._motion else GL.GL_NONE,
                   GL.GL_COLOR_ATTACHMENT5 if self._motion else GL.GL_NONE]
        GL.glDrawBuffers(6, targets)
        for k in range(3, 6):
            if targets[k] != GL.GL_NONE:
                GL.glClearBufferfv(GL.GL_COLOR, k, np.zeros(4, dtype=np.float32))
        if shade:
            GL.glClearBufferfv(GL.GL_COLOR, 0, np.array([*self._uniforms["background"], 1.0], dtype=np.float32))
        GL.glClearBufferfv(GL.GL_COLOR, 1, np.array([np.inf, 0, 0, 0], dtype=np.float32))
        GL.glClearBufferuiv(GL.GL_COLOR, 2, np.zeros(4, dtype=np.uint32))
        GL.glClearBufferfv(GL.GL_DEPTH, 0, np.zeros(1, dtype=np.float32))

        GL.glUseProgram(program)
        GL.glUniformMatrix4fv(GL.glGetUniformLocation(program, "view"), 1, GL.GL_FALSE, self._view)
        GL.glUniformMatrix4fv(GL.glGetUniformLocation(program, "projection"), 1, GL.GL_FALSE, self._projection)
        if shade:
            for name, value in self._uniforms.items():
                loc = GL.glGetUniformLocation(program, name)
                if loc < 0:
                    continue
                if np.ndim(value) == 0:
                    GL.glUniform1f(loc, float(value))
                else:
                    GL.glUniform3f(loc, *(float(x) for x in value))
        GL.glFrontFace(GL.GL_CW)   # OpenCV's y-down image flips GL's winding
        GL.glCullFace(GL.GL_BACK)
        if self.cull:
            self._static.draw()
            self._people.draw(self._visible_ranges())
        else:
            for mesh in (self._static, self._people):
                mesh.draw(np.array([[0, mesh.n_faces]]), cull=False)

        return self._read_back(shade)

    def _read_back(self, shade: bool) -> RenderResult:
        """The drawn frame's targets as a :class:`RenderResult`."""
        w, h = self.settings.width, self.settings.height
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        extra = {}
        if self._normals:
            normal = np.empty((h, w, 4), dtype=np.float32)
            GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT3)
            GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_FLOAT, normal)
            extra["normal"] = np.ascontiguousarray(normal[..., :3])
        if self._motion:
            motion = np.empty((2, h, w, 4), dtype=np.float32)
            for k in range(2):
                GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT4 + k)
                GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_FLOAT, motion[k])
            extra["motion"] = np.ascontiguousarray(np.concatenate([motion[0, ..., :3], motion[1, ..., :3]], axis=-1))
        depth = np.empty((h, w), dtype=np.float32)
        label = np.empty((h, w), dtype=np.uint32)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT1)
        GL.glReadPixels(0, 0, w, h, GL.GL_RED, GL.GL_FLOAT, depth)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT2)
        GL.glReadPixels(0, 0, w, h, GL.GL_RED_INTEGER, GL.GL_UNSIGNED_INT, label)
        if shade:
            rgb = np.empty((h, w, 3), dtype=np.uint8)
            GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
            GL.glReadPixels(0, 0, w, h, GL.GL_RGB, GL.GL_UNSIGNED_BYTE, rgb)
        else:
            rgb = np.zeros((h, w, 3), dtype=np.uint8)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        return RenderResult(rgb=rgb, depth=depth, instance=(label & 0xFFFF).astype(np.uint16),
                            semantic=(label >> 16).astype(np.uint8), extra=extra)

    # ------------------------------------------------------------------ close

    def close(self) -> None:
        """Free the GL objects and the context."""
        if self._platform is None:
            return
        try:
            self._platform.make_current()
            for mesh in (self._static, self._people):
                if mesh is not None:
                    mesh.delete()
            GL.glDeleteRenderbuffers(len(self._rbos), self._rbos)
            GL.glDeleteFramebuffers(1, [self._fbo])
            for program in self._programs.values():
                GL.glDeleteProgram(program)
        finally:
            self._static = self._people = None
            self._platform.delete_context()
            self._platform = None
