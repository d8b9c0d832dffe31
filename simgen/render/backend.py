"""Choose and check the offscreen OpenGL backend (EGL or OSMesa) for MuJoCo rendering.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, so the choice has to happen before
that import. ``select_backend`` therefore probes each candidate in a short subprocess (which imports
mujoco with that backend, creates a GL context and reads GL_RENDERER / GL_VENDOR / GL_VERSION);
``configure_backend`` then sets ``MUJOCO_GL`` in this process. Call it at the start of a worker,
before anything imports mujoco. ``current_gl_info`` reads the strings in-process once mujoco is loaded.

Order: an explicit ``MUJOCO_GL`` (egl or osmesa) is honoured alone; otherwise egl, then osmesa.
On a GPU machine EGL can silently fall back to Mesa's llvmpipe (software) when the NVIDIA EGL vendor
file is missing; ``require_gpu=True`` turns a software renderer into an error.
"""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass

SUPPORTED_BACKENDS: tuple[str, ...] = ("egl", "osmesa")
#: The Debian/Ubuntu package that provides each backend's library.
APT_PACKAGES: dict[str, str] = {"egl": "libegl1", "osmesa": "libosmesa6"}
#: Substrings of GL_RENDERER that mean software rasterisation.
SOFTWARE_RENDERERS: tuple[str, ...] = ("llvmpipe", "softpipe", "swrast", "software rasterizer")
NVIDIA_EGL_VENDOR_FILE = "/usr/share/glvnd/egl_vendor.d/10_nvidia.json"

log = logging.getLogger(__name__)

_PROBE_SCRIPT = r"""
import json, sys
import mujoco
ctx = mujoco.GLContext(16, 16)
ctx.make_current()
from OpenGL import GL
def s(name):
    v = GL.glGetString(name)
    return v.decode("utf-8", "replace") if v else ""
info = {"renderer": s(GL.GL_RENDERER), "vendor": s(GL.GL_VENDOR), "version": s(GL.GL_VERSION)}
ctx.free()
sys.stdout.write("GLINFO " + json.dumps(info) + "\n")
"""


class RenderBackendError(RuntimeError):
    """No usable offscreen GL backend (or not the one required)."""


@dataclass(frozen=True)
class GLInfo:
    """The backend in use and the GL strings of its context (recorded in dataset manifests)."""

    backend: str
    renderer: str
    vendor: str
    version: str

    @property
    def is_software(self) -> bool:
        r = self.renderer.lower()
        return any(s in r for s in SOFTWARE_RENDERERS)

    def to_manifest(self) -> dict[str, object]:
        return {**asdict(self), "software": self.is_software}

    def describe(self) -> str:
        kind = "software" if self.is_software else "hardware"
        return f"MUJOCO_GL={self.backend}: {self.renderer} ({self.vendor}, OpenGL {self.version}, {kind})"


def _install_hint(backends: tuple[str, ...] | list[str]) -> str:
    pkgs = " ".join(APT_PACKAGES[b] for b in backends if b in APT_PACKAGES)
    return f"install the system package(s) with `apt-get install -y {pkgs}`"


def probe_backend(backend: str, timeout_s: float = 120.0) -> GLInfo:
    """Create a GL context with ``backend`` in a subprocess and return its GL strings.

    Raises RenderBackendError (naming the package to install) when the context cannot be created.
    """
    backend = backend.lower()
    if backend not in SUPPORTED_BACKENDS:
        raise RenderBackendError(f"unsupported offscreen backend {backend!r}; use one of {SUPPORTED_BACKENDS}")
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _PROBE_SCRIPT],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout_s,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise RenderBackendError(
            f"MUJOCO_GL={backend}: creating a GL context timed out after {timeout_s:.0f} s"
        ) from None
    for line in proc.stdout.splitlines():
        if line.startswith("GLINFO "):
            data = json.loads(line[len("GLINFO ") :])
            return GLInfo(backend=backend, renderer=data["renderer"], vendor=data["vendor"], version=data["version"])
    tail = (proc.stderr.strip().splitlines() or ["(no error output)"])[-1]
    raise RenderBackendError(f"MUJOCO_GL={backend}: no OpenGL context ({tail}); {_install_hint([backend])}")


def check_gpu(info: GLInfo, require_gpu: bool) -> GLInfo:
    """Return ``info``; raise RenderBackendError when a GPU is required but the renderer is software."""
    if require_gpu and info.is_software:
        raise RenderBackendError(
            f"a GPU renderer was required but MUJOCO_GL={info.backend} gives the software renderer "
            f"{info.renderer!r} ({info.vendor}). With EGL on an NVIDIA machine check that the driver is installed "
            f"and that {NVIDIA_EGL_VENDOR_FILE} exists; or run without requiring a GPU"
        )
    return info


def select_backend(
    require_gpu: bool = False,
    environ: Mapping[str, str] | None = None,
    probe: Callable[[str], GLInfo] = probe_backend,
) -> GLInfo:
    """Find a working offscreen backend without importing mujoco here.

    An explicit MUJOCO_GL is honoured (and only it is tried); otherwise egl, then osmesa.
    """
    env = os.environ if environ is None else environ
    requested = env.get("MUJOCO_GL", "").strip().lower()
    if requested and requested not in SUPPORTED_BACKENDS:
        raise RenderBackendError(
            f"MUJOCO_GL={requested!r} is not an offscreen backend; set MUJOCO_GL to one of {SUPPORTED_BACKENDS} "
            "or unset it to choose automatically"
        )
    candidates = [requested] if requested else list(SUPPORTED_BACKENDS)
    errors: list[str] = []
    for backend in candidates:
        try:
            info = probe(backend)
        except RenderBackendError as e:
            log.info("render backend %s does not work: %s", backend, e)
            errors.append(str(e))
            continue
        log.info("render backend: %s", info.describe())
        return check_gpu(info, require_gpu)
    raise RenderBackendError(
        "no offscreen OpenGL backend works (tried "
        + ", ".join(candidates)
        + "): "
        + "; ".join(errors)
        + f". For software rendering {_install_hint(candidates)}"
    )


def configure_backend(require_gpu: bool = False, probe: Callable[[str], GLInfo] = probe_backend) -> GLInfo:
    """Select a backend and set MUJOCO_GL (and PYOPENGL_PLATFORM) in this process; call before importing mujoco.

    If mujoco is already imported, the backend it loaded cannot change: the selection must then agree with
    MUJOCO_GL, otherwise RenderBackendError explains the import order.
    """
    info = select_backend(require_gpu=require_gpu, probe=probe)
    if "mujoco" in sys.modules and os.environ.get("MUJOCO_GL", "").lower() != info.backend:
        raise RenderBackendError(
            f"mujoco was imported before the render backend was chosen (MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}, "
            f"selected {info.backend!r}); call configure_backend() before the first `import mujoco`"
        )
    os.environ["MUJOCO_GL"] = info.backend
    os.environ.setdefault("PYOPENGL_PLATFORM", info.backend)
    return info


def current_gl_info(require_gpu: bool = False) -> GLInfo:
    """GL strings of a fresh context in this process (mujoco must be importable with the current MUJOCO_GL)."""
    backend = os.environ.get("MUJOCO_GL", "").lower()
    if backend not in SUPPORTED_BACKENDS:
        raise RenderBackendError(f"MUJOCO_GL={backend!r}: set it to egl or osmesa (see configure_backend)")
    import mujoco

    try:
        ctx = mujoco.GLContext(16, 16)
        ctx.make_current()
    except Exception as e:  # mujoco raises plain exceptions for a missing library
        raise RenderBackendError(f"MUJOCO_GL={backend}: no OpenGL context ({e}); {_install_hint([backend])}") from e
    try:
        from OpenGL import GL

        def s(name: int) -> str:
            v = GL.glGetString(name)
            return v.decode("utf-8", "replace") if v else ""

        info = GLInfo(backend, s(GL.GL_RENDERER), s(GL.GL_VENDOR), s(GL.GL_VERSION))
    finally:
        ctx.free()
    return check_gpu(info, require_gpu)
