"""The robot's ``mujoco.MjSpec`` and its edits, shared by the training scene (``envs.scene``) and the deployment
simulation (``deploy.sim_loop``), so that both simulate the robot the policy was trained on."""

from __future__ import annotations

import mujoco

from .description import RobotDescription


def robot_spec(robot: RobotDescription, fixed_base: bool, fixed_base_height: float,
               arm_gravity_compensation: float) -> mujoco.MjSpec:
    """The robot's MJCF as a spec, edited as the task's ``env.robot`` says (fixed base, arm weight)."""
    spec = mujoco.MjSpec.from_file(robot.xml_path)
    if fixed_base:
        fix_base(spec, robot, fixed_base_height)
    if arm_gravity_compensation:
        compensate_arm_gravity(spec, robot, arm_gravity_compensation)
    return spec


def fix_base(spec: mujoco.MjSpec, robot: RobotDescription, height: float) -> None:
    """Weld the torso in the air: delete its free joint and place it ``height`` [m] above the origin."""
    base = spec.body(robot.base_body)
    spec.delete(base.first_joint())
    base.pos = [0.0, 0.0, height]


def compensate_arm_gravity(spec: mujoco.MjSpec, robot: RobotDescription, fraction: float) -> None:
    """Cancel ``fraction`` of the weight of every arm body except the EE payload (MuJoCo body gravcomp).

    MuJoCo's gravcomp is an upward force at each body's centre of mass, so the arm's weight is cancelled for
    the whole robot, not only for the arm's drives: with fraction 1 the feet carry 505 N instead of 605 N
    (``tests/robots/test_model.py``). A payload keeps its weight (its body is left at gravcomp 0)."""
    stack = [spec.body(robot.arm_base_body)]
    while stack:
        body = stack.pop()
        body.gravcomp = 0.0 if body.name == robot.ee_payload_body else fraction
        stack.extend(body.bodies)


SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG, "pgs": mujoco.mjtSolver.mjSOL_PGS}


def apply_physics(model: mujoco.MjModel, timestep: float | None = None, solver: str | None = None,
                  iterations: int | None = None, tolerance: float | None = None) -> None:
    """Physics settings over the model's (None: keep the MJCF's), for training (``env.sim``) and the deploy loop."""
    if timestep is not None:
        model.opt.timestep = timestep
    if solver is not None:
        model.opt.solver = SOLVERS[solver]
    if iterations is not None:
        model.opt.iterations = iterations
    if tolerance is not None:
        model.opt.tolerance = tolerance


def physics_timestep(robot: RobotDescription, timestep: float | None = None) -> float:
    """[s] the physics step of a setting: ``timestep``, or the MJCF's when None."""
    return float(timestep) if timestep is not None else float(mujoco.MjModel.from_xml_path(robot.xml_path).opt.timestep)
