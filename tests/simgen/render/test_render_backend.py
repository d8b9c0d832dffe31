import os

import pytest

from simgen.render import backend
from simgen.render.backend import (
    GLInfo,
    RenderBackendError,
    check_gpu,
    configure_backend,
    current_gl_info,
    probe_backend,
    select_backend,
)

LLVMPIPE = GLInfo("egl", "llvmpipe (LLVM 15.0.6, 256 bits)", "Mesa/X.org", "4.5 (Compatibility Profile) Mesa 22.3.6")
NVIDIA = GLInfo("egl", "NVIDIA H100 80GB HBM3/PCIe/SSE2", "NVIDIA Corporation", "4.6.0 NVIDIA 550.54")


def _failing(backend_name: str) -> GLInfo:
    raise RenderBackendError(f"MUJOCO_GL={backend_name}: no OpenGL context (library not found)")


def test_probe_of_egl_reads_real_gl_strings():
    info = probe_backend("egl")  # EGL works headless on this machine (Mesa llvmpipe or a GPU driver)
    assert info.backend == "egl"
    assert info.renderer and info.vendor
    assert any(ch.isdigit() for ch in info.version)
    assert info.to_manifest()["renderer"] == info.renderer
    assert info.to_manifest()["software"] == info.is_software
    assert info.describe().startswith("MUJOCO_GL=egl: " + info.renderer)


def test_osmesa_probe_works_or_names_the_package():
    try:
        info = probe_backend("osmesa")
    except RenderBackendError as e:
        assert "libosmesa6" in str(e) and "apt-get install -y" in str(e)
    else:
        assert info.backend == "osmesa" and info.renderer


def test_in_process_gl_info_matches_the_backend():
    assert os.environ["MUJOCO_GL"] == "egl"  # tests/conftest.py sets it before mujoco is imported
    info = current_gl_info()
    assert info.backend == "egl" and info.renderer


def test_software_detection_and_gpu_requirement():
    assert LLVMPIPE.is_software and not NVIDIA.is_software
    assert LLVMPIPE.describe().endswith("software)") and NVIDIA.describe().endswith("hardware)")
    assert check_gpu(LLVMPIPE, require_gpu=False) is LLVMPIPE
    assert check_gpu(NVIDIA, require_gpu=True) is NVIDIA
    with pytest.raises(RenderBackendError, match="llvmpipe") as e:
        check_gpu(LLVMPIPE, require_gpu=True)
    assert backend.NVIDIA_EGL_VENDOR_FILE in str(e.value)


def test_explicit_mujoco_gl_is_honoured_alone():
    tried = []

    def probe(name):
        tried.append(name)
        return GLInfo(name, "llvmpipe", "Mesa", "4.5")

    assert select_backend(environ={"MUJOCO_GL": "osmesa"}, probe=probe).backend == "osmesa"
    assert tried == ["osmesa"]
    with pytest.raises(RenderBackendError, match="libosmesa6"):
        select_backend(environ={"MUJOCO_GL": "osmesa"}, probe=_failing)
    with pytest.raises(RenderBackendError, match="not an offscreen backend"):
        select_backend(environ={"MUJOCO_GL": "glfw"}, probe=probe)


def test_automatic_order_is_egl_then_osmesa():
    tried = []

    def probe(name):
        tried.append(name)
        if name == "egl":
            raise RenderBackendError("MUJOCO_GL=egl: no OpenGL context")
        return GLInfo(name, "llvmpipe", "Mesa", "4.5")

    assert select_backend(environ={}, probe=probe).backend == "osmesa"
    assert tried == ["egl", "osmesa"]


def test_nothing_works_names_the_system_packages():
    with pytest.raises(RenderBackendError) as e:
        select_backend(environ={}, probe=_failing)
    msg = str(e.value)
    assert "tried egl, osmesa" in msg
    assert "apt-get install -y libegl1 libosmesa6" in msg


def test_require_gpu_fails_loudly_on_software(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    with pytest.raises(RenderBackendError, match="GPU renderer was required"):
        select_backend(require_gpu=True, probe=lambda name: LLVMPIPE)
    assert select_backend(require_gpu=True, probe=lambda name: NVIDIA) is NVIDIA


def test_configure_backend_sets_mujoco_gl_and_guards_the_import_order(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    assert configure_backend(probe=lambda name: GLInfo(name, "llvmpipe", "Mesa", "4.5")).backend == "egl"
    assert os.environ["MUJOCO_GL"] == "egl"
    # mujoco is already imported in this test process with egl: choosing osmesa now must fail clearly
    monkeypatch.delenv("MUJOCO_GL")

    def only_osmesa(name):
        if name == "egl":
            raise RenderBackendError("no egl")
        return GLInfo(name, "llvmpipe", "Mesa", "4.5")

    import mujoco  # noqa: F401

    with pytest.raises(RenderBackendError, match="before the first `import mujoco`"):
        configure_backend(probe=only_osmesa)


def test_unsupported_backend_name():
    with pytest.raises(RenderBackendError, match="unsupported"):
        probe_backend("glx")
