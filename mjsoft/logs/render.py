"""Render a log to video offscreen: the logged states, drawn by MuJoCo, written as H.264 MP4.

Needs an OpenGL backend without a display and PyAV for the MP4 (pip install 'mjsoft[video]'):
- EGL (Debian: libegl1 libgl1-mesa-dri; on a GPU machine, its driver), the default here;
- OSMesa (Debian: libosmesa6), software only, used when MUJOCO_GL=osmesa.
MUJOCO_GL, if set, picks the backend (egl, osmesa, glfw for a desktop).

The model is rebuilt from the log's spec.toml with a backdrop added (a gradient skybox: water
blue or air grey); states are set from the logged rows, so the video shows the run exactly as
it was simulated, at `speed` times real time.
"""

from __future__ import annotations

import importlib
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from mjsoft.build.generator import arm_mjspec
from mjsoft.errors import MissingDependency, UsageError
from mjsoft.files import atomic_output
from mjsoft.logs.reader import LogError, LogReader, model_binary, read_model, read_spec
from mjsoft.spec.units import PSI

INSTALL_GL = ("no OpenGL backend for offscreen rendering ({why}); install EGL "
              "(apt-get install libegl1 libgl1-mesa-dri) or OSMesa (apt-get install libosmesa6, then "
              "MUJOCO_GL=osmesa)")
INSTALL_AV = "MP4 writing needs PyAV: pip install 'mjsoft[video]'"


@dataclass(frozen=True)
class View:
    """Where the camera is: a camera of the model by name, or a free camera around the arm."""

    camera: str | None = None
    azimuth: float = 90.0  # degrees; 90 looks along +y at the arm's x-z bending plane
    elevation: float = -10.0  # degrees
    distance: float | None = None  # m; default: 1.8 x the arm's rest length
    width: int = 640
    height: int = 480


def gl_backends() -> list[str]:
    """The backends to try, in order: MUJOCO_GL if set, else EGL then OSMesa."""
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    return [chosen] if chosen in ("egl", "osmesa", "glfw") else ["egl", "osmesa"]


def open_gl_context(width: int, height: int):
    """(backend name, current GL context) for offscreen rendering; MissingDependency if none works."""
    errors = []
    for name in gl_backends():
        try:
            with warnings.catch_warnings():  # glfw warns before it fails; the error says it all
                warnings.simplefilter("ignore")
                backend = importlib.import_module(f"mujoco.{name}")
                _check_library(name)
                context = backend.GLContext(width, height)
                context.make_current()
            return name, context
        except Exception as exc:  # noqa: BLE001 - each backend fails in its own way (ImportError, GL errors)
            errors.append(f"{name}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}")
    raise MissingDependency(INSTALL_GL.format(why="; ".join(errors)))


def _check_library(backend: str) -> None:
    """Raise when the backend's library is missing, before a context is made of it.

    mujoco.osmesa.GLContext fails half-way through __init__ without libOSMesa, and its __del__
    then prints an "Exception ignored" traceback; PyOpenGL's functions are false when their
    library was not found (its documented check), so ask first.
    """
    if backend == "osmesa":
        from OpenGL import osmesa

        if not bool(osmesa.OSMesaCreateContextExt):
            raise RuntimeError("libOSMesa was not found on this machine")


def render_model(spec, width: int, height: int) -> mujoco.MjModel:
    """The arm's model with a backdrop and an offscreen buffer of the video's size."""
    mjspec = arm_mjspec(spec)
    add_backdrop(mjspec, spec.medium.kind, width, height)
    return mjspec.compile()


def add_backdrop(mjspec: mujoco.MjSpec, medium: str, width: int, height: int) -> None:
    """A gradient skybox (water blue or air grey), some ambient light and an offscreen buffer of
    at least width x height, added to an MjSpec (the arm's, or a task scene built on it)."""
    top, bottom = ((0.55, 0.75, 0.9), (0.05, 0.2, 0.35)) if medium == "water" else ((0.9, 0.9, 0.92), (0.55, 0.57, 0.6))
    mjspec.add_texture(name="backdrop", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                       builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=list(top), rgb2=list(bottom),
                       width=256, height=256)
    mjspec.visual.global_.offwidth = max(width, mjspec.visual.global_.offwidth)
    mjspec.visual.global_.offheight = max(height, mjspec.visual.global_.offheight)
    mjspec.visual.headlight.ambient = [0.35, 0.35, 0.35]


def frame_rows(time: np.ndarray, speed: float, fps: float, start: float | None, end: float | None) -> np.ndarray:
    """Index of the logged row shown in each video frame: the last row at or before the frame's time.

    Time runs along the rows (a reset that sends the clock back starts a new stretch, shown in turn).
    """
    elapsed = np.concatenate([[0.0], np.cumsum(np.maximum(np.diff(time), 0.0))])
    clock = time[0] + elapsed
    t0 = clock[0] if start is None else max(start, clock[0])
    t1 = clock[-1] if end is None else min(end, clock[-1])
    if t1 < t0:
        raise UsageError(f"--start/--end: the window {t0:g}-{t1:g} s holds no logged state "
                         f"(the log spans {clock[0]:g}-{clock[-1]:g} s)")
    frames = int(np.floor((t1 - t0) * fps / speed + 1e-9)) + 1
    wanted = t0 + np.arange(frames) * speed / fps
    return np.clip(np.searchsorted(clock, wanted + 1e-9, side="right") - 1, 0, len(time) - 1)


def render_video(log: str | Path | LogReader, out: str | Path, *, speed: float = 1.0, fps: float = 30.0,
                 view: View = View(), start: float | None = None, end: float | None = None,
                 progress=None) -> tuple[Path, int, str]:
    """Write an MP4 of the logged run; returns (path, frames written, GL backend used)."""
    out = Path(out)
    if out.suffix.lower() != ".mp4":
        raise UsageError(f"--video: {out}: the file name must end in .mp4")
    if not speed > 0 or not fps > 0:
        raise UsageError("--speed and --fps must be > 0")
    if view.width % 2 or view.height % 2 or view.width < 16 or view.height < 16:
        raise UsageError("--size: width and height must be even numbers of at least 16 pixels (H.264)")
    try:
        import av
    except ImportError:
        raise MissingDependency(INSTALL_AV) from None
    reader = log if isinstance(log, LogReader) else LogReader(log)
    spec = read_spec(reader)
    states = reader.states()
    if not len(states.state):
        raise LogError(f"{reader.path}: no recorded steps to render")
    rows = frame_rows(states.time, speed, fps, start, end)

    backend, context = open_gl_context(view.width, view.height)
    try:
        if model_binary(reader) is not None:  # a task scene: as it ran
            model = read_model(reader)
            model.vis.global_.offwidth = max(view.width, model.vis.global_.offwidth)
            model.vis.global_.offheight = max(view.height, model.vis.global_.offheight)
        else:
            model = render_model(spec, view.width, view.height)
        data = mujoco.MjData(model)
        camera = _camera(model, spec, view)
        option, scene = mujoco.MjvOption(), mujoco.MjvScene(model, maxgeom=4000)
        try:
            gl = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        except mujoco.FatalError as exc:  # a backend that "opened" without a working context (glfw, no display)
            raise MissingDependency(INSTALL_GL.format(why=f"{backend}: {str(exc).splitlines()[0]}")) from None
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, gl)
        viewport = mujoco.MjrRect(0, 0, view.width, view.height)
        rgb = np.empty((view.height, view.width, 3), dtype=np.uint8)
        with atomic_output(out) as f:
            with av.open(f, mode="w", format="mp4") as container:
                stream = container.add_stream("libx264", rate=int(round(fps)))
                stream.width, stream.height, stream.pix_fmt = view.width, view.height, "yuv420p"
                stream.options = {"crf": "20"}
                for k, row in enumerate(rows.tolist()):
                    mujoco.mj_setState(model, data, states.state[row], states.state_spec)
                    mujoco.mj_forward(model, data)
                    mujoco.mjv_updateScene(model, data, option, None, camera, mujoco.mjtCatBit.mjCAT_ALL, scene)
                    mujoco.mjr_render(viewport, scene, gl)
                    # The actual pressures (the activations) of every actuator, in model order.
                    mujoco.mjr_overlay(mujoco.mjtFont.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT, viewport,
                                       f"{spec.name}  t = {data.time:.2f} s  (x{speed:g})",
                                       "  ".join(f"{p:4.1f}" for p in data.act / PSI) + " psi", gl)
                    mujoco.mjr_readPixels(rgb, None, viewport, gl)
                    frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb[::-1]), format="rgb24")
                    for packet in stream.encode(frame):
                        container.mux(packet)
                    if progress is not None and (k % 30 == 0 or k == len(rows) - 1):
                        progress(k + 1, len(rows))
                for packet in stream.encode():
                    container.mux(packet)
        gl.free()
    finally:
        context.free()
    return out, len(rows), backend


def _camera(model: mujoco.MjModel, spec, view: View) -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    if view.camera is not None:
        cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, view.camera)
        if cid < 0:
            names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)]
            raise UsageError(f"--camera: the model has no camera {view.camera!r} (cameras: {', '.join(names)})")
        camera.type, camera.fixedcamid = mujoco.mjtCamera.mjCAMERA_FIXED, cid
        return camera
    down = 1.0 if spec.base.pointing == "down" else -1.0
    centre = np.array(spec.base.position) - [0.0, 0.0, down * spec.rest_length / 2]
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = centre
    camera.distance = view.distance if view.distance is not None else 1.8 * spec.rest_length
    camera.azimuth, camera.elevation = view.azimuth, view.elevation
    return camera
