"""Roll a policy out on a batch of evaluation runs (one env per run) and record what the metrics need."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from collections.abc import Callable

import torch

from deploy.commander import Commander
from deploy.suites import APPROACH_S, SETTLE_S, Run

from ..env import LocoManipEnv
from .arrays import TorchOps


@dataclass
class Trace:
    """Samples of every step k (T) for every run (B), poses in the task frame T."""

    runs: list[Run]
    dt: float
    time: torch.Tensor  # (T,) [s] since the start
    pos: torch.Tensor  # (T, B, 3) measured EE position
    quat: torch.Tensor  # (T, B, 4)
    pos_des: torch.Tensor  # (T, B, 3) desired
    quat_des: torch.Tensor  # (T, B, 4)
    foot_height: torch.Tensor  # (T, B, 4) [m]
    swing_cmd: torch.Tensor  # (T, B, 4) [m] the commanded swing height of each foot (0 in stance)
    base_vel: torch.Tensor  # (T, B, 3) base linear velocity, base frame
    base_cmd: torch.Tensor  # (T, B, 3) the base velocity command (v_x, v_y, w_z) the step was taken under
    height: torch.Tensor  # (T, B) torso height above the ground [m]
    scored: torch.Tensor  # (T, B) steps of the scored phase, before any fall
    fell: torch.Tensor  # (B,) the run ended in a fall before its end (deploy.fall: the env's terminations in the
    #                     evaluation), or its simulation diverged
    fell_in_approach: torch.Tensor  # (B,) ... before its scored phase began
    feet: tuple[str, ...] = ()  # the robot's feet, in the order of foot_height's last axis
    contact: torch.Tensor | None = None  # (T, B, 4) bool: the foot in contact after step k (the env's contact rule)
    contact_cmd: torch.Tensor | None = None  # (T, B, 4) bool: the schedule's desired contact step k acted under


def progress_bar(k: int, total: int, width: int = 40) -> None:
    done = int(width * k / max(total, 1))
    sys.stderr.write(f"\r  [{'#' * done}{'.' * (width - done)}] {k * 100 // max(total, 1):3d}% ")
    if k == total:
        sys.stderr.write("\n")
    sys.stderr.flush()


def rollout(env: LocoManipEnv, policy: Callable, runs: list[Run], max_duration: float | None = None,
            progress: bool = True, on_step: Callable | None = None, seed: int = 0) -> Trace:
    """Run ``policy`` (observations -> actions) on ``runs``; env must have one env per run.

    Run r starts from initial state number ``r.start`` of a sequence drawn from the env's reset distribution
    by a generator seeded with ``seed`` (the state and the gait phase): start k is the same for every run,
    batch and perturbation.
    ``on_step(k, desired_pos_t, desired_quat_t)`` is called after every step (e.g. a video recorder);
    its ``close()``, if any, at the end.
    """
    if env.num_envs != len(runs):
        raise ValueError(f"the env has {env.num_envs} envs for {len(runs)} runs")
    gaits = {r.gait for r in runs}
    if len(gaits) != 1:
        raise ValueError(f"one gait per batch, got {sorted(gaits)}")
    gait = gaits.pop()
    if gait is not None:  # otherwise the env keeps its task's gait
        env.commands.gait.set_gait(gait)
    commander = Commander(runs, TorchOps(env.device))
    env.commands.ee.external = commander
    gen = torch.Generator(device=env.device).manual_seed(seed)
    qpos, qvel = env.sample_initial_states(max(r.start for r in runs) + 1, gen)
    phase = torch.rand(len(qpos), generator=gen, device=env.device)  # the gait phase belongs to the start too:
    which = torch.tensor([r.start for r in runs], device=env.device)  # the env's own draw shifts when a
    env.reset(initial_state=(qpos[which], qvel[which]))              # perturbation switches its randomizer on
    with torch.inference_mode():  # the env's state is made of inference tensors
        env.commands.gait.phase[:] = phase[which]
    commander.begin(env.robot.ee_pos_t, env.robot.ee_quat_t)
    env.commands.base_velocity.fixed = commander.base_commands(env.commands.ee.time)
    obs = env.refresh_commands()
    duration = max(r.total_duration for r in runs)
    steps = math.ceil(min(duration, max_duration or duration) / env.step_dt)
    ends = torch.tensor([r.total_duration for r in runs], device=env.device)
    start = APPROACH_S + SETTLE_S
    rec = {k: [] for k in ("pos", "quat", "pos_des", "quat_des", "foot_height", "swing_cmd", "base_vel", "base_cmd",
                           "height", "scored", "contact", "contact_cmd")}
    fell = torch.zeros(len(runs), dtype=torch.bool, device=env.device)
    fell_in_approach = torch.zeros_like(fell)
    for k in range(steps):
        with torch.inference_mode():
            actions = policy(obs)
        time_next = env.commands.ee.time + env.step_dt
        base_cmd = env.commands.base_velocity.command.clone()  # the command the policy acted on
        contact_cmd = env.commands.gait.desired_contact > 0.5  # the schedule of the step about to be taken
        env.commands.base_velocity.fixed = commander.base_commands(time_next)
        obs, _, _, terminated, _, info = env.step(actions)
        # a fall (or a diverged simulation, which the env resets) counts while its run lasts: a run batched with
        # longer ones is not charged for what its robot does after its end
        failed = (terminated | info["diverged"]) & (time_next < ends + 0.5 * env.step_dt)
        fell_in_approach |= failed & ~fell & (time_next < start - 0.5 * env.step_dt)
        fell |= failed
        t = env.commands.ee.time.clone()  # per env: restarts after a fall (no longer scored then)
        pos_des, quat_des = commander.desired(t, env.robot)
        for name, value in (("pos", env.robot.ee_pos_t), ("quat", env.robot.ee_quat_t),
                            ("pos_des", pos_des), ("quat_des", quat_des), ("foot_height", env.robot.foot_height),
                            ("swing_cmd", env.commands.gait.swing_height),
                            ("base_vel", env.robot.base_lin_vel_b), ("base_cmd", base_cmd),
                            ("height", env.robot.base_height),
                            ("scored", (t >= start) & (t <= ends) & ~fell),
                            ("contact", env.buffers.contact), ("contact_cmd", contact_cmd)):
            rec[name].append(value.clone())
        if on_step is not None:
            on_step(k, pos_des, quat_des)
        if progress:
            progress_bar(k + 1, steps)
    if on_step is not None and hasattr(on_step, "close"):
        on_step.close()
    env.commands.ee.external = None
    env.commands.base_velocity.fixed = None
    stacked = {k: torch.stack(v) for k, v in rec.items()}
    time = torch.arange(1, steps + 1, dtype=torch.float32) * env.step_dt
    return Trace(runs=runs, dt=env.step_dt, time=time, fell=fell, fell_in_approach=fell_in_approach,
                 feet=tuple(env.robot_desc.feet),
                 **{k: v for k, v in stacked.items() if k != "time"})
