"""Headless video of an evaluation run and the interactive viewer.

Offscreen rendering uses MuJoCo's ``Renderer``; choose the GL backend with ``MUJOCO_GL`` (``egl`` or
``osmesa``) before MuJoCo is imported (``play.py`` defaults to ``egl`` when there is no display). The
camera follows the torso of env 0; the desired EE pose is drawn as a small frame (red x, green y, blue z)
with a sphere at its origin.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np

from .. import lie

FPS = 25  # every second control step at 50 Hz


def _add_marker(scene: mujoco.MjvScene, pos: np.ndarray, rot: np.ndarray) -> None:
    """A sphere and three axis capsules at the desired EE pose."""
    def add(kind, size, p, mat, rgba):
        if scene.ngeom >= scene.maxgeom:
            return
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], kind, size, p, mat.reshape(-1), rgba)
        scene.ngeom += 1

    add(mujoco.mjtGeom.mjGEOM_SPHERE, np.array([0.02, 0, 0]), pos, np.eye(3), np.array([1.0, 0.8, 0.0, 0.8]))
    for axis, rgba in enumerate(([1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1])):
        direction = rot[:, axis]
        # a capsule is along its local z: build a frame whose z is the axis
        z = direction / np.linalg.norm(direction)
        x = np.cross(z, [0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        mat = np.stack((x, np.cross(z, x), z), axis=1)
        add(mujoco.mjtGeom.mjGEOM_CAPSULE, np.array([0.005, 0.04, 0]), pos + 0.04 * z, mat, np.array(rgba, float))


class VideoRecorder:
    """Per-step callback of ``rollout``: renders env 0 with its EE target; ``close`` writes the mp4."""

    def __init__(self, env, path: str, width: int = 640, height: int = 480):
        self.env, self.path = env, path
        self.renderer = mujoco.Renderer(env.backend.get_model(0), height, width)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = env.scene.base_body
        self.camera.distance, self.camera.elevation, self.camera.azimuth = 3.0, -20.0, 135.0
        self.frames: list[np.ndarray] = []

    def __call__(self, step: int, desired_pos_t, desired_quat_t) -> None:
        if step % max(1, round(1.0 / (FPS * self.env.step_dt))):
            return
        env = self.env
        data = env.backend.get_data(0)
        self.renderer.update_scene(data, self.camera)
        robot = env.robot
        yaw = robot.yaw_quat_w[:1]
        pos_w = (robot.task_origin_w[:1] + lie.quat_apply(yaw, desired_pos_t[:1]))[0].cpu().numpy()
        rot_w = lie.matrix_from_quat(lie.quat_mul(yaw, desired_quat_t[:1]))[0].cpu().numpy()
        _add_marker(self.renderer.scene, pos_w.astype(np.float64), rot_w.astype(np.float64))
        self.frames.append(self.renderer.render().copy())

    def close(self) -> None:
        import imageio.v2 as imageio

        os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
        with imageio.get_writer(self.path, fps=FPS, macro_block_size=1) as writer:
            for frame in self.frames:
                writer.append_data(frame)
        self.renderer.close()


def view(env, policy) -> None:
    """MuJoCo's passive viewer on env 0 while the policy runs; a clear message without a display."""
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        print("--viewer needs a display (no DISPLAY/WAYLAND_DISPLAY here); use --video out.mp4 for headless "
              "rendering instead")
        return
    import time

    import mujoco.viewer
    import torch

    obs = env.reset()
    model, data = env.backend.get_model(0), env.backend.get_data(0)
    with mujoco.viewer.launch_passive(model, data) as viewer:
        while viewer.is_running():
            start = time.time()
            with torch.inference_mode():
                obs, *_ = env.step(policy(obs))
            mujoco.mj_copyData(data, model, env.backend.get_data(0))
            viewer.sync()
            time.sleep(max(0.0, env.step_dt - (time.time() - start)))
