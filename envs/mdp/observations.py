"""Observations (docs/design.md, "Observation groups"), paper table 4: pure term functions
``f(env, **params) -> (N, d)`` listed per group in the config (``env.observations.groups``: group -> ordered
terms with parameters, as reward terms); each term's size d is inferred from its output. The paper's groups
(``cfg/base.yaml`` writes them out), sizes for ANYmal-D with its 6-DoF arm (J = 18 joints, F = 4 feet, H = 4
history steps):

policy (155)                                       privileged (32)
  joint_pos_history   H J  q_{t-1..t-H} - q_0         feet_contact        F  1 if in contact
  projected_gravity     3  R_B^T (0, 0, -1)           feet_friction       F  static friction per foot
  base_lin_vel          3  R_B^T v_W [m/s]            feet_air_time       F  current air time [s]
  base_ang_vel          3  w_B [rad/s]                base_wrench         6  torso force, torque in B
  joint_pos             J  q_t - q_0 [rad]            base_push           6  last push (dv, dw) in B
  joint_vel             J  qdot_t [rad/s]             base_mass           1  torso mass change [kg]
  actions               J  a_{t-1}                    ee_wrench           6  EE force (and 0 torque) in B
  base_velocity_command 3  v_b command                ee_mass             1  EE payload [kg]
  ee_twist_command      6  v_EE, w_EE in the command frame
  ee_goal_pose_command  7  goal position, quaternion (w x y z) in the command frame
  ee_waypoint_pose_command 7  the next step's waypoint, as the goal (the pose-command variant, not the paper's)
  swing_height_command  F  h_f of the gait
  command               d  a further command term's (params: term), none in the paper's groups
  constant              d  a fixed value (params: value), a probe in place of a measured term
critic-only terms (a group that only train.obs_groups.critic names; not in the paper's groups, cfg/anymal_d_arm_cpu.yaml):
  ee_waypoint_error 6  (r_i - r_EE, theta_i boxminus theta_EE) in T, unsaturated
  ee_trajectory_phase 3  alpha, time to go [s], hold left [s]
  ee_pose           7  EE position, quaternion (w x y z, w >= 0) in T
Joint order: actuator order (the robot description's joint_names); joint terms take a ``joints`` selection by
name (``envs.scene.Scene.joint_ids``). With ``observations.noise`` the student noise U(+-noise_scale * range)
of ``noise_ranges`` is added to those terms of ``policy`` (distillation); the optional group ``policy_clean``
is ``policy`` without noise (for the teacher). ``deploy.observations`` computes the same terms with numpy.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import torch
from tensordict import TensorDict

from .. import lie
from ..env_cfg import ObservationsCfg
from .terms import Joints, Term, TermManager

if TYPE_CHECKING:
    from ..env import LocoManipEnv



# ------------------------------------------------------------------------------------- policy terms
def joint_pos_history(env: "LocoManipEnv", joints: Joints = None) -> torch.Tensor:
    """q_{t-1..t-H} - q_0, most recent step first, H = observations.history_length."""
    j = env.scene.joint_ids(joints)
    return (env.buffers.joint_pos_history[:, :, j] - env.scene.default_joint_pos[j]).flatten(1)


def projected_gravity(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.projected_gravity_b


def base_lin_vel(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.base_lin_vel_b


def base_ang_vel(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.base_ang_vel_b


def joint_pos(env: "LocoManipEnv", joints: Joints = None) -> torch.Tensor:
    j = env.scene.joint_ids(joints)
    return env.robot.joint_pos[:, j] - env.scene.default_joint_pos[j]


def joint_vel(env: "LocoManipEnv", joints: Joints = None) -> torch.Tensor:
    return env.robot.joint_vel[:, env.scene.joint_ids(joints)]


def actions(env: "LocoManipEnv", joints: Joints = None) -> torch.Tensor:
    """The last action applied, a_{t-1} relative to the action the policy is about to take (raw: within
    +-ACTION_LIMIT sigma_a, larger ones reset their env, mdp.actions), of the ``joints`` selected."""
    return env.buffers.actions[:, env.scene.joint_ids(joints)]


def base_velocity_command(env: "LocoManipEnv") -> torch.Tensor:
    """(v_x, v_y, w_z) commanded in the base frame."""
    return env.commands.base_velocity.command


def ee_twist_command(env: "LocoManipEnv") -> torch.Tensor:
    """The observed EE twist command (v_EE, w_EE) in each env's command frame (commands.manager)."""
    ee = env.commands.ee_observed  # computed at stage 8 (commands.manager)
    return torch.cat((ee.lin, ee.ang), dim=-1)


def ee_goal_pose_command(env: "LocoManipEnv") -> torch.Tensor:
    """The EE goal position and orientation (w x y z, w >= 0) in each env's command frame."""
    ee = env.commands.ee_observed
    return torch.cat((ee.goal_pos, ee.goal_quat), dim=-1)


def ee_waypoint_pose_command(env: "LocoManipEnv") -> torch.Tensor:
    """The pose the EE is commanded to reach at the next control step (position, quaternion w x y z, w >= 0) in
    each env's command frame: the pose-command variant's input in place of the twist (cfg/*_pose.yaml)."""
    ee = env.commands.ee_observed
    return torch.cat((ee.waypoint_pos, ee.waypoint_quat), dim=-1)


def swing_height_command(env: "LocoManipEnv") -> torch.Tensor:
    """The gait's desired swing height h_f of each foot [m]."""
    return env.commands.gait.swing_height


def command(env: "LocoManipEnv", term: str) -> torch.Tensor:
    """The command of a further command term (``commands.terms.<term>``)."""
    terms = env.commands.terms
    if term not in terms:
        raise ValueError(f"observation term 'command': no command term '{term}'; configured: {list(terms)}")
    return terms[term].command


# --------------------------------------------------------------------------------- privileged terms
def feet_contact(env: "LocoManipEnv") -> torch.Tensor:
    return env.buffers.contact.float()


def feet_friction(env: "LocoManipEnv") -> torch.Tensor:
    return env.randomized.friction


def feet_air_time(env: "LocoManipEnv") -> torch.Tensor:
    return env.buffers.air_time


def base_wrench(env: "LocoManipEnv") -> torch.Tensor:
    q, w = env.robot.base_quat_w, env.randomized.torso_wrench.value
    return torch.cat((lie.quat_apply_inv(q, w[:, :3]), lie.quat_apply_inv(q, w[:, 3:])), dim=-1)


def base_push(env: "LocoManipEnv") -> torch.Tensor:
    r, q = env.randomized, env.robot.base_quat_w
    recent = (r.push_age < env.cfg.observations.push_report_s).unsqueeze(-1)
    push = torch.cat((lie.quat_apply_inv(q, r.push[:, :3]), lie.quat_apply_inv(q, r.push[:, 3:])), dim=-1)
    return torch.where(recent, push, 0.0)


def base_mass(env: "LocoManipEnv") -> torch.Tensor:
    return env.randomized.torso_mass_delta.unsqueeze(-1)


def ee_wrench(env: "LocoManipEnv") -> torch.Tensor:
    force_b = lie.quat_apply_inv(env.robot.base_quat_w, env.randomized.ee_force.value)
    return torch.cat((force_b, torch.zeros_like(force_b)), dim=-1)


def ee_mass(env: "LocoManipEnv") -> torch.Tensor:
    return env.randomized.ee_mass.unsqueeze(-1)


def constant(env: "LocoManipEnv", value: list[float]) -> torch.Tensor:
    """(N, len(value)) of ``value`` for every env: a probe in place of a measured term of the same size, e.g. the
    override ``"env.observations.groups.privileged.ee_mass={func: constant, params: {value: [1.8]}}"`` evaluates
    a teacher that believes in a 1.8 kg payload whatever it carries."""
    return torch.tensor(value, dtype=torch.float32, device=env.device).expand(env.num_envs, len(value))


# ------------------------------------------------------------------------------ critic-only terms
# What the mani return depends on and the actor cannot see (a group only the critics read, train.obs_groups):
# the unsaturated waypoint error and the trajectory's phase. Read from the sampled trajectory; an evaluation's
# external trajectory leaves the phase stale (no critic runs there).
def ee_waypoint_error(env: "LocoManipEnv") -> torch.Tensor:
    """(r_i - r_EE, theta_i boxminus theta_EE) in T [m, rad] = (v_EE, w_EE) dt, unsaturated: the step the mani
    rewards of the next control step compare the EE against."""
    ee = env.commands.ee
    return torch.cat((ee.lin_vel, ee.ang_vel), dim=-1) * env.step_dt


def ee_trajectory_phase(env: "LocoManipEnv") -> torch.Tensor:
    """(alpha, D - t [s], hold left [s]): alpha = clamp(t / D, 0, 1) of the trajectory, its time to go (>= 0)
    and the time left to hold its goal once reached."""
    ee = env.commands.ee
    alpha = (ee.elapsed / ee.duration).clamp(0.0, 1.0)
    to_go = (ee.duration - ee.elapsed).clamp_min(0.0)
    return torch.stack((alpha, to_go, ee.hold_left), dim=-1)


def ee_pose(env: "LocoManipEnv") -> torch.Tensor:
    """The EE position [m] and orientation (w x y z, w >= 0) in T."""
    return torch.cat((env.robot.ee_pos_t, lie.quat_canonical(env.robot.ee_quat_t)), dim=-1)


class ObservationManager(TermManager):
    """Builds the configured observation groups (``groups``: group -> its terms, named "<group>/<term>" in
    ``terms``); adds the student noise when configured. The column slice of every term (``slices[group][term]``)
    is known after the first ``compute``."""

    module = sys.modules[__name__]

    def __init__(self, cfg: ObservationsCfg, gen: torch.Generator):
        super().__init__()
        self.cfg, self.gen = cfg, gen
        self.groups: dict[str, list[Term]] = {
            group: [self.add(name, t, f"observations.groups.{group}.{name}", name=f"{group}/{name}")
                    for name, t in terms.items()]
            for group, terms in cfg.groups.items()}
        self.slices: dict[str, dict[str, slice]] = {}
        self._noise_scale: torch.Tensor | None = None

    def _layout(self, values: dict[str, list[torch.Tensor]]) -> None:
        for group, parts in values.items():
            start, self.slices[group] = 0, {}
            for term, x in zip(self.groups[group], parts):
                self.slices[group][term.key] = slice(start, start + x.shape[1])
                start += x.shape[1]

    def _noise(self, policy: torch.Tensor) -> torch.Tensor:
        if self._noise_scale is None:
            scale = torch.zeros(policy.shape[1], device=policy.device)
            for name, rng in self.cfg.noise_ranges.items():
                scale[self.slices["policy"][name]] = rng * self.cfg.noise_scale
            self._noise_scale = scale
        u = torch.rand(policy.shape, generator=self.gen, device=policy.device)
        return (2.0 * u - 1.0) * self._noise_scale

    def compute(self, env: "LocoManipEnv", add_noise: bool = True) -> TensorDict:
        """The observation groups; ``add_noise=False`` leaves the noise out (draws nothing) even if configured."""
        values = {g: [t.func(env, **t.params) for t in terms] for g, terms in self.groups.items()}
        if not self.slices:
            self._layout(values)
        groups = {g: torch.cat(parts, dim=-1) for g, parts in values.items()}
        policy = groups["policy"]
        if self.cfg.noise and add_noise:
            groups["policy"] = policy + self._noise(policy)
        if self.cfg.clean_copy:
            groups["policy_clean"] = policy
        return TensorDict(groups, batch_size=[policy.shape[0]], device=policy.device)
