"""State that reward and observation terms read, beyond the robot state. Written in two stages of the step
(and at reset): stage 1 records what the step starts from (``begin_step``: the action a_t, the EE pose the
current twist command was made from and the waypoint it aims at), stage 4 what the step did (``update``: contact
timers, joint history).

Foot contact timers follow the usual convention: a foot is in contact when the vertical contact force on
it exceeds ``contact_force`` [N];
    first_contact = contact and not contact_prev     (touch-down this step)
    first_air     = not contact and contact_prev     (lift-off this step)
    on touch-down: last_air_time = air_time, air_time = 0;   on lift-off: last_contact_time = contact_time
    air_time += dt while in the air; contact_time += dt while in contact.
"""

from __future__ import annotations

import torch

from ..scene import RobotData


class MdpBuffers:
    """Contact timers, joint-position history, last actions, the previous EE pose and the last two waypoints
    (N envs)."""

    def __init__(self, num_envs: int, num_joints: int, num_feet: int, history_length: int, contact_force: float,
                 device: torch.device):
        n, f = num_envs, num_feet
        zeros = lambda *shape, dtype=torch.float32: torch.zeros(*shape, dtype=dtype, device=device)  # noqa: E731
        self.contact_force = contact_force
        self.contact = zeros(n, f, dtype=torch.bool)
        self.first_contact = zeros(n, f, dtype=torch.bool)
        self.air_time = zeros(n, f)
        self.contact_time = zeros(n, f)
        self.last_air_time = zeros(n, f)
        self.last_contact_time = zeros(n, f)
        self.joint_pos_history = zeros(n, history_length, num_joints)  # [:, 0] is the previous step
        self.actions = zeros(n, num_joints)  # a_t
        self.prev_actions = zeros(n, num_joints)  # a_{t-1}
        self.prev_ee_pos_t = zeros(n, 3)  # EE pose in T at the previous step (when the command was made)
        self.prev_ee_quat_t = zeros(n, 4)
        self.prev_ee_quat_t[:, 0] = 1.0
        self.prev_joint_pos = zeros(n, num_joints)
        # the waypoint (in T) the twist command of this step aims at, and the previous step's: the path's velocity
        # (waypoint_pos_t - prev_waypoint_pos_t) / dt
        self.waypoint_pos_t = zeros(n, 3)
        self.prev_waypoint_pos_t = zeros(n, 3)

    def begin_step(self, actions: torch.Tensor, robot: RobotData, waypoint_pos_t: torch.Tensor) -> None:
        """Stage 1: a_{t-1} <- a_t, a_t <- actions; the EE pose (in T) before the physics step, from which the
        current twist command was computed, and the waypoint it aims at (read by the tracking rewards and
        metrics)."""
        self.prev_actions.copy_(self.actions)
        self.actions.copy_(actions)
        self.prev_ee_pos_t = robot.ee_pos_t.clone()
        self.prev_ee_quat_t = robot.ee_quat_t.clone()
        self.prev_waypoint_pos_t = self.waypoint_pos_t
        self.waypoint_pos_t = waypoint_pos_t.clone()

    def update(self, robot: RobotData, dt: float) -> None:
        """Stage 4: contact timers and the joint-position history, from the new state."""
        contact = robot.foot_force_w[..., 2] > self.contact_force
        self.first_contact = contact & ~self.contact
        first_air = ~contact & self.contact
        self.last_air_time = torch.where(self.first_contact, self.air_time, self.last_air_time)
        self.last_contact_time = torch.where(first_air, self.contact_time, self.last_contact_time)
        self.air_time = torch.where(contact, 0.0, self.air_time + dt)
        self.contact_time = torch.where(contact, self.contact_time + dt, 0.0)
        self.contact = contact
        # history of the joint positions of the previous steps, most recent first
        self.joint_pos_history = torch.roll(self.joint_pos_history, 1, dims=1)
        self.joint_pos_history[:, 0] = self.prev_joint_pos
        self.prev_joint_pos = robot.joint_pos.clone()

    def reset(self, ids: torch.Tensor, robot: RobotData) -> None:
        """Fresh buffers for the envs ``ids`` at their reset state."""
        for buf in (self.air_time, self.contact_time, self.last_air_time, self.last_contact_time,
                    self.actions, self.prev_actions):
            buf[ids] = 0.0
        contact = robot.foot_force_w[ids, :, 2] > self.contact_force
        self.contact[ids] = contact
        self.first_contact[ids] = False
        self.joint_pos_history[ids] = robot.joint_pos[ids].unsqueeze(1)
        self.prev_joint_pos[ids] = robot.joint_pos[ids]
        self.prev_ee_pos_t[ids] = robot.ee_pos_t[ids]
        self.prev_ee_quat_t[ids] = robot.ee_quat_t[ids]
        # a new episode's path starts at its EE: its first step's path velocity is the twist toward the waypoint
        self.waypoint_pos_t[ids] = robot.ee_pos_t[ids]
