"""How many of a task's EE goals can the robot reach at all? Inverse kinematics (Pinocchio) over
goals drawn exactly as the task's EE command draws them (``sample_goal_positions``, ``reference_orientation``,
``perturb_orientation``), before blaming a policy for the error left on them.

Each goal is solved two or three times, with the robot at its default pose standing at its nominal torso height, T the
base's yaw frame at the task-frame height (the robot at rest, so T is where the command puts it):
  arm only:    the 6 arm joints within their limits, the torso where it stands;
  action box:  (tasks whose arm actions offset the default pose q_0 by s clamp(a, -1, 1)) the arm joints
               within q_0 +- s and their limits: what the policy's action space can command;
  whole body:  the arm plus the torso's height in [--min-height, nominal + 0.05] m and its roll and pitch
               within +-(--max-tilt) rad (the torso's degrees of freedom that move the EE in T; T follows
               the torso's x, y and yaw, so those do not);
by damped least squares on the pose error e = [p_g - p; Log(R_g R^T)] (``deploy.baselines.kinematics``),
    dq = J^T (J J^T + lambda^2 I)^-1 e,   q <- clip(q + dq),   --iterations steps from the default arm pose
and from --restarts random arm poses (whole body: for the goals the arm alone did not reach); a goal is
reached when |p_g - p| <= --pos-tol and the angle of R_g R^T <= --rot-tol. Prints the fraction of goals reached (and reached in position alone), overall and by
the goal's distance from the shoulder.

    python scripts/reachability.py                                   # anymal_d_arm_cpu's whole-ball goals
    python scripts/reachability.py --task anymal_d_arm --goals 2000
    python scripts/reachability.py env.robot.default_arm_pos=[0,0,1.57,0,-1,0] env.actions.arm_scale=1.57
"""

from __future__ import annotations

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402
import torch  # noqa: E402

from deploy.baselines.kinematics import Kinematics, damped_pinv_solve, pose_error  # noqa: E402
from envs import lie  # noqa: E402
from envs.mdp.commands.ee_trajectory import perturb_orientation, reference_orientation, sample_goal_positions  # noqa: E402
from envs.tasks import load_task  # noqa: E402
from robots import ROBOTS  # noqa: E402

BANDS = ((0.0, 0.5), (0.5, 0.75), (0.75, 1.0))  # [m] distance of the goal from the shoulder


def goals(cfg, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions (n, 3), rotations (n, 3, 3), shoulder (3,)) of n whole-ball goals in T (max_goal_distance
    ignored: it limits goals relative to the EE, not what can be reached)."""
    import mujoco

    robot = ROBOTS[cfg.robot.name]
    model = mujoco.MjModel.from_xml_path(robot.xml_path)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, robot.shoulder_site)
    height = cfg.commands.ee.task_frame_height or robot.nominal_base_height
    shoulder = torch.tensor(model.site_pos[site], dtype=torch.float32)  # in the torso frame, as the env takes it
    gen = torch.Generator().manual_seed(seed)
    pos = sample_goal_positions(n, cfg.commands.ee, shoulder, -height, gen)
    quat = perturb_orientation(reference_orientation(pos), cfg.commands.ee.orientation_perturbation, gen)
    rot = lie.matrix_from_quat(quat).double().numpy()  # (w, x, y, z) quaternions as the env keeps them
    return pos.double().numpy(), rot, shoulder.double().numpy()


class Solver:
    """Damped least-squares IK of the EE pose over the arm joints (and, ``whole_body``, torso z, roll, pitch)."""

    def __init__(self, kin: Kinematics, cfg, args, whole_body: bool, arm_range: tuple | None = None):
        robot = kin.robot
        self.kin, self.args, self.whole_body = kin, args, whole_body
        self.arm = np.array(robot.joint_indices("arm"))
        self.arm_range = arm_range or (kin.lower[self.arm], kin.upper[self.arm])  # (lo, hi) of the arm joints
        self.cols = list(kin.v_idx[self.arm]) + ([2, 3, 4] if whole_body else [])  # base v: body z, roll, pitch
        self.default = np.array(robot.default_pose(cfg.robot.default_arm_pos))
        self.height = robot.nominal_base_height
        self.t_height = cfg.commands.ee.task_frame_height or robot.nominal_base_height

    def configuration(self, arm, z, roll, pitch) -> np.ndarray:
        joints = self.default.copy()
        joints[self.arm] = arm
        quat = pin.Quaternion(pin.rpy.rpyToMatrix(roll, pitch, 0.0)).coeffs()  # x y z w
        return self.kin.configuration([0.0, 0.0, z], [quat[3], *quat[:3]], joints)

    def solve(self, pos_t, rot, arm0) -> tuple[float, float]:
        """(position error [m], angle [rad]) left after --iterations from arm pose ``arm0``."""
        kin, a = self.kin, self.args
        target = pos_t + np.array([0.0, 0.0, self.t_height])  # T -> world for a torso at the origin
        arm, z, roll, pitch = arm0.copy(), self.height, 0.0, 0.0
        lo, hi = self.arm_range
        arm = np.clip(arm, lo, hi)
        for _ in range(a.iterations):
            q = self.configuration(arm, z, roll, pitch)
            kin.update(q)
            p, r = kin.pose(kin.ee)
            e = pose_error(target, rot, p, r)
            if np.linalg.norm(e[:3]) <= a.pos_tol and np.linalg.norm(e[3:]) <= a.rot_tol:
                break
            jac = kin.jacobian(kin.ee)[:, self.cols]
            dq = damped_pinv_solve(jac, np.concatenate([np.clip(e[:3], -0.1, 0.1), np.clip(e[3:], -0.3, 0.3)]),
                                   0.05, 0.05)
            arm = np.clip(arm + dq[:len(self.arm)], lo, hi)
            if self.whole_body:  # small tilts: body-frame rates ~ roll / pitch rates
                z = float(np.clip(z + dq[-3], a.min_height, self.height + 0.05))
                roll = float(np.clip(roll + dq[-2], -a.max_tilt, a.max_tilt))
                pitch = float(np.clip(pitch + dq[-1], -a.max_tilt, a.max_tilt))
        kin.update(self.configuration(arm, z, roll, pitch))
        p, r = kin.pose(kin.ee)
        e = pose_error(target, rot, p, r)
        return float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))


def action_box(cfg, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The arm joint targets a policy can command when its arm actions offset the default pose:
    q* = q_0 + s clamp(a / sigma, -c, c) in [q_0 - s c, q_0 + s c] (c: each joint's ``actions.clamp``, 1 where not
    named), within the joint limits [lo, hi]; None when the arm's actions offset the current joints (no bound but
    the limits)."""
    if cfg.actions.arm_reference != "default" or cfg.actions.hold_arm:
        return None
    robot = ROBOTS[cfg.robot.name]
    c = np.array(robot.joint_values(cfg.actions.clamp, 1.0))[robot.joint_indices("arm")]
    q0, reach = np.array(cfg.robot.default_arm_pos), np.asarray(cfg.actions.arm_scale) * c
    return np.maximum(lo, q0 - reach), np.minimum(hi, q0 + reach)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="anymal_d_arm_cpu")
    parser.add_argument("overrides", nargs="*", help="dotted overrides of the task config, e.g. "
                        "env.robot.default_arm_pos=[0,0,1.57,0,-1,0] env.actions.arm_scale=1.5")
    parser.add_argument("--goals", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--iterations", type=int, default=300)
    parser.add_argument("--restarts", type=int, default=3, help="random arm poses tried after the default one")
    parser.add_argument("--pos-tol", type=float, default=0.01, help="[m]")
    parser.add_argument("--rot-tol", type=float, default=math.radians(5.0), help="[rad]")
    parser.add_argument("--min-height", type=float, default=0.40, help="[m] lowest torso (the termination's)")
    parser.add_argument("--max-tilt", type=float, default=0.3, help="[rad] torso roll / pitch")
    args = parser.parse_args(argv)
    cfg = load_task(args.task, args.overrides).env
    kin = Kinematics(ROBOTS[cfg.robot.name])
    pos, rot, shoulder = goals(cfg, args.goals, args.seed)
    distance = np.linalg.norm(pos - shoulder, axis=-1)
    rng = np.random.default_rng(args.seed)
    arm = np.array(kin.robot.joint_indices("arm"))
    lo, hi = kin.lower[arm], kin.upper[arm]
    starts = [np.array(cfg.robot.default_arm_pos)] + [rng.uniform(lo, hi) for _ in range(args.restarts)]
    print(f"# {args.task}: {args.goals} goals (seed {args.seed}), reached = within {args.pos_tol * 100:.0f} cm "
          f"and {math.degrees(args.rot_tol):.0f} deg; {1 + args.restarts} starts x {args.iterations} iterations")
    print(f"{'solver':>11} {'goals':>12} {'n':>5} {'pose reached':>13} {'position reached':>17} {'median best pos err [m]':>24}")
    pose_ok, best_pos = np.zeros(args.goals, dtype=bool), np.full(args.goals, np.inf)
    solvers = [("arm only", Solver(kin, cfg, args, False)), ("whole body", Solver(kin, cfg, args, True))]
    box = action_box(cfg, lo, hi)
    if box is not None:  # first, as each row keeps the goals reached by the rows before it
        solvers.insert(0, ("action box", Solver(kin, cfg, args, False, box)))
        print(f"# action box (the arm's targets the policy can command, default pose +- arm_scale x clamp "
              f"within the limits): lo {np.round(box[0], 2).tolist()} hi {np.round(box[1], 2).tolist()}")
    for name, solver in solvers:  # a row keeps the rows before its solutions (the torso may stay put)
        for i in range(args.goals):
            for start in starts if not pose_ok[i] else ():
                err = solver.solve(pos[i], rot[i], start)
                best_pos[i] = min(best_pos[i], err[0])
                pose_ok[i] |= err[0] <= args.pos_tol and err[1] <= args.rot_tol
                if pose_ok[i]:
                    break
        pos_ok = best_pos <= args.pos_tol  # position alone (the starts stop at the first pose reached)
        for band, (a, b) in [(("all", (0.0, np.inf)))] + [(f"{a:.2f}-{b:.2f} m", (a, b)) for a, b in BANDS]:
            sel = (distance >= a) & (distance < b)
            if sel.any():
                print(f"{name:>11} {band:>12} {int(sel.sum()):>5} {pose_ok[sel].mean():>13.1%} {pos_ok[sel].mean():>17.1%} "
                      f"{np.median(best_pos[sel]):>24.3f}", flush=True)


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
