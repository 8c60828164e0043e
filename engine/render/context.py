"""Creating and releasing GL contexts: headless EGL first, OSMesa only as a fallback.

Mixing EGL and GLX in one process can kill it (docs/platform.md): after an EGL context is
released, `release_context` calls `eglReleaseThread()` so that a glfw/GLX window made current
later in the same process still works.
"""

from __future__ import annotations

import ctypes
import ctypes.util

import moderngl

from snhc.content.errors import NoContextError

GL_VERSION = 330


def headless_context(size: tuple[int, int] | None = None) -> moderngl.Context:
    """A standalone GL 3.3+ core context without a display (EGL, else OSMesa).

    `size` is accepted for the contract; the renderer draws into its own framebuffer object,
    so the context itself needs no surface of any size.
    """
    try:
        # moderngl's stub types the **settings values as dicts; backend is a string
        return moderngl.create_standalone_context(require=GL_VERSION,
                                                  backend="egl")  # type: ignore[arg-type]
    except Exception as egl_error:  # no libEGL / no EGL device: try OSMesa
        try:
            return _osmesa_context(size)
        except Exception as osmesa_error:
            raise NoContextError(
                f"no headless OpenGL {GL_VERSION // 100}.{GL_VERSION % 100 // 10} context: "
                f"EGL failed ({egl_error}); OSMesa failed ({osmesa_error}). "
                "Install libegl1 libegl-mesa0 libgl1-mesa-dri (Debian)."
            ) from egl_error


def release_context(ctx: moderngl.Context) -> None:
    """Release `ctx` and, for EGL, the thread's EGL state (see the module docstring)."""
    ctx.release()
    _egl_release_thread()


def _egl_release_thread() -> None:
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    try:
        egl = ctypes.CDLL(name)
    except OSError:
        return
    egl.eglReleaseThread.restype = ctypes.c_uint
    egl.eglReleaseThread()


# OSMesa attribute names and values (GL/osmesa.h)
_OSMESA_ATTRIBS = (0x22, 0x1908, 0x30, 24, 0x33, 0x34, 0x36, 3, 0x37, 3, 0)  # RGBA, depth 24,
# core profile 3.3, 0-terminated
_GL_UNSIGNED_BYTE = 0x1401


class _OSMesaLoader:
    """The loader object `moderngl.init_context` wants: GL function addresses by name."""

    def __init__(self, size: tuple[int, int]) -> None:
        name = ctypes.util.find_library("OSMesa") or "libOSMesa.so.8"
        self.lib = ctypes.CDLL(name)
        self.lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        self.lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        self.lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        attribs = (ctypes.c_int * len(_OSMESA_ATTRIBS))(*_OSMESA_ATTRIBS)
        self.handle = self.lib.OSMesaCreateContextAttribs(attribs, None)
        if not self.handle:
            raise RuntimeError("OSMesaCreateContextAttribs failed")
        w, h = size
        self.buffer = (ctypes.c_ubyte * (w * h * 4))()  # the context's own surface
        if not self.lib.OSMesaMakeCurrent(
            ctypes.c_void_p(self.handle), self.buffer, _GL_UNSIGNED_BYTE, w, h
        ):
            raise RuntimeError("OSMesaMakeCurrent failed")

    def load_opengl_function(self, name: str) -> int:
        return self.lib.OSMesaGetProcAddress(name.encode()) or 0

    def release(self) -> None:
        self.lib.OSMesaDestroyContext(ctypes.c_void_p(self.handle))


def _osmesa_context(size: tuple[int, int] | None = None) -> moderngl.Context:
    """An OSMesa context (libosmesa6; Mesa dropped OSMesa in 25.1, so this is a fallback)."""
    moderngl.init_context(loader=_OSMesaLoader(size or (16, 16)))
    return moderngl.get_context()
