"""Typed configuration of the loco-manipulation environment. One frozen dataclass per section.

Every field has its unit and meaning beside it; defaults are those of the paper's teacher task
(``cfg/base.yaml`` writes them out). YAML loads into these classes through ``cfg.loader``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

Range = tuple[float, float]


@dataclass(frozen=True)
class SimCfg:
    num_envs: int = 4096
    backend: Literal["mujoco", "warp"] = "mujoco"
    nthread: int = 0  # MuJoCo threads for the CPU backend; 0 = every CPU of this process
    decimation: int = 8  # physics steps per control step: 400 Hz / 50 Hz
    # physics settings over the robot model's (null: the MJCF's: 400 Hz, Newton, 100 iterations, tolerance 1e-8);
    # the control period is decimation * timestep (benchmarks/physics_profile.py --candidates measures them)
    timestep: float | None = None  # [s]
    solver: Literal["newton", "cg", "pgs"] | None = None
    iterations: int | None = None
    tolerance: float | None = None
    episode_length_s: float = 20.0  # [s] time-out (a truncation)
    seed: int = 0

    def __post_init__(self) -> None:
        bad = [f"{name} must be {rule}, got {value}" for name, value, ok, rule in (
            ("env.sim.num_envs", self.num_envs, self.num_envs >= 1, ">= 1"),
            ("env.sim.decimation", self.decimation, self.decimation >= 1, ">= 1"),
            ("env.sim.episode_length_s", self.episode_length_s, self.episode_length_s > 0, "> 0"),
            ("env.sim.nthread", self.nthread, self.nthread >= 0, ">= 0 (0: every CPU)"),
            ("env.sim.timestep", self.timestep, self.timestep is None or self.timestep > 0, "> 0"),
            ("env.sim.iterations", self.iterations, self.iterations is None or self.iterations >= 1, ">= 1"),
            ("env.sim.tolerance", self.tolerance, self.tolerance is None or self.tolerance >= 0, ">= 0")) if not ok]
        if self.backend == "warp" and self.solver == "pgs":
            bad.append("env.sim.solver pgs is not in MuJoCo Warp (Newton and CG only): use env.sim.solver=newton "
                       "(or null: the MJCF's) with the warp backend")
        if bad:
            raise ValueError("; ".join(bad))


@dataclass(frozen=True)
class RobotCfg:
    name: str = "anymal_d_arm"  # a key of robots.ROBOTS
    fixed_base: bool = False  # weld the torso in the air (arm-only sanity task)
    fixed_base_height: float = 1.0  # [m] torso height above the ground when fixed
    arm_gravity_compensation: float = 0.0  # fraction of the arm's weight cancelled (MuJoCo body gravcomp);
    # 0 is the paper's robot. The arm-only sanity task uses 1: with offset actions a zero action then holds
    # the arm instead of letting it fold onto the torso within 0.5 s.
    # [rad] the arm's default pose (reset pose and reference of the joint-position observations), six values
    # in actuator order; null keeps the robot's (robots/anymal_d_arm.py DEFAULT_ARM_POS). A checkpoint's
    # config and ONNX card carry it, so play.py and deploy/ use the pose the policy was trained with.
    default_arm_pos: tuple[float, ...] | None = None
    init_joint_noise: float = 0.1  # [rad] U(+-) added to every default joint position at reset
    init_yaw_range: float = math.pi  # [rad] initial heading U(+-)


@dataclass(frozen=True)
class ActionsCfg:
    # q_target = q_ref + scale * clamp(a / sigma, -c, c), clipped to the joint limits (docs/design.md, "Actions")
    # q_ref per joint group: "current", the joint positions now (the paper's: a PD torque of kp * offset,
    # whatever the pose); "default", the default pose (the standard of legged_gym / Isaac Lab: a = 0 holds the
    # stance), which the decoupled baseline's legs policy uses (cfg/anymal_d_arm_walk_cpu.yaml) while its arm
    # (held in training, moved by an arm controller's targets in the evaluation) stays "current"
    leg_reference: Literal["current", "default"] = "current"
    arm_reference: Literal["current", "default"] = "current"
    sigma: float = 1.0  # sigma_a, fixed normalisation of the Gaussian actions
    arm_scale: float | tuple[float, ...] = 0.5  # [rad] largest arm offset per step (50 N m static torque at kp
    # 100); one value per arm joint (the description's arm order) to size each joint's range on its own
    leg_scale: float = 0.75  # [rad] largest leg offset per step (60 N m static torque at kp 80)
    # the clamp c_j of each joint, q_target = q_ref + s_j clamp(a_j / sigma, -c_j, c_j), by joint selection
    # ("arm", "legs", a joint-name regex) -> c_j > 0; joints not named: 1. c_j > 1 widens a joint's range
    # without changing what the actions inside the old one do (a resumed policy keeps its behaviour there)
    clamp: dict[str, float] = field(default_factory=dict)
    # Action latency (mdp.actions.TargetDelay): the targets computed at control step t reach the drives
    # latency_steps control steps and latency_substeps physics substeps later (0, 0: at once, the paper's)
    latency_steps: int = 0
    latency_substeps: int = 0  # < sim.decimation
    # the arm's PD targets are its default joint positions and its actions are ignored (observed as 0): the
    # legs-only policy of the decoupled baseline, whose arm a separate controller moves
    hold_arm: bool = False

    def __post_init__(self) -> None:
        if self.latency_steps < 0 or self.latency_substeps < 0:
            raise ValueError(f"env.actions.latency_steps and latency_substeps must be >= 0, got "
                             f"{self.latency_steps}, {self.latency_substeps}")
        if not all(c > 0 for c in self.clamp.values()):
            raise ValueError(f"env.actions.clamp: every joint's clamp must be > 0, got {dict(self.clamp)}")
        for name in ("leg_reference", "arm_reference"):
            if getattr(self, name) not in ("current", "default"):
                raise ValueError(f"env.actions.{name} must be current or default, got '{getattr(self, name)}'")


@dataclass(frozen=True)
class EeCommandCfg:
    """EE trajectories in the task frame T (docs/design.md, "EE trajectories")."""

    sphere_radius: float = 1.0  # [m] goals uniform in this ball around the shoulder
    reject_box_min: tuple[float, float, float] = (-0.6, -0.45, -0.45)  # [m] torso+hips cuboid in T
    reject_box_max: tuple[float, float, float] = (0.6, 0.45, 0.2)  # [m]
    min_goal_height: float = 0.1  # [m] goals at least this high above the ground
    max_goal_distance: float | None = None  # [m] goals at most this far from the EE (None: anywhere, the paper)
    # [decision, CPU recipes] a fraction of the goals drawn uniformly in the ball of radius near_goal_distance
    # about the EE (still inside the workspace ball, outside the cuboid, above the ground) instead of in the whole
    # ball: short moves and holds near where the arm is, where the precision kernels have a slope (0: the paper)
    near_goal_fraction: float = 0.0
    near_goal_distance: float = 0.3  # [m]
    orientation_perturbation: float = math.pi / 4  # [rad] U(+-) about each reference axis
    duration_range: Range = (1.0, 5.0)  # [s] trajectory duration, before the speed limits
    max_lin_speed: float = 0.5  # [m/s] durations stretch so that the mean speed stays below this
    max_ang_speed: float = 1.5  # [rad/s] likewise for the rotation
    hold_range: Range = (0.5, 2.0)  # [s] hold the goal this long, then sample the next
    local_fraction: float = 0.3  # fraction of trajectories re-planned from the current EE pose each step
    # The OBSERVED twist command is saturated to these norms [decision]; the rewards use the paper's
    # command (r_i - r_EE)/dt. Unsaturated, an EE 50 cm off its waypoint early in training is commanded
    # 25 m/s (a 3 rad orientation error 150 rad/s): such outliers dominate the running observation
    # statistics. The limits keep every command the tracking rewards can score (errors up to ~10 cm)
    # exact. null = observe the unsaturated command.
    max_twist_lin: float | None = 5.0  # [m/s]
    max_twist_ang: float | None = 10.0  # [rad/s]
    task_frame_height: float | None = None  # [m] T origin above the ground; None: robot's nominal height

    def __post_init__(self) -> None:
        if not 0.0 <= self.near_goal_fraction <= 1.0:
            raise ValueError(f"env.commands.ee.near_goal_fraction must be in [0, 1], got {self.near_goal_fraction}")
        if self.near_goal_distance <= 0.0:
            raise ValueError(f"env.commands.ee.near_goal_distance must be > 0 [m], got {self.near_goal_distance}")


@dataclass(frozen=True)
class BaseVelocityCfg:
    lin_vel_x: Range = (-0.25, 0.25)  # [m/s] U, base frame
    lin_vel_y: Range = (-0.25, 0.25)  # [m/s]
    ang_vel_z: Range = (-0.25, 0.25)  # [rad/s]
    resample_range: Range = (4.0, 8.0)  # [s] between resamples
    zero_probability: float = 0.2  # probability that a resample is the zero command (stand still)


@dataclass(frozen=True)
class GaitShapeCfg:
    """One gait (envs.mdp.commands.gait): the phase offset of each foot, by foot name, and the swing fraction."""

    offsets: dict[str, float]  # foot name (robots.<robot>.FEET) -> phase [cycles] at which its swing starts
    swing_fraction: float  # d: fraction of the cycle each foot swings (0: never)


def _default_gaits() -> dict[str, GaitShapeCfg]:
    # the quadruped gaits for feet named LF, LH, RF, RH (a robot with other feet writes its own table)
    return {
        # static walk (the training gait): LF, RH, RF, LH swing one after the other
        "static_walk": GaitShapeCfg({"LF": 0.0, "LH": 0.75, "RF": 0.5, "RH": 0.25}, 0.25),
        # trot (evaluation only): diagonal pairs LF+RH, then RF+LH
        "trot": GaitShapeCfg({"LF": 0.0, "LH": 0.5, "RF": 0.5, "RH": 0.0}, 0.5),
        "stand": GaitShapeCfg({"LF": 0.0, "LH": 0.0, "RF": 0.0, "RH": 0.0}, 0.0),
    }


@dataclass(frozen=True)
class GaitCfg:
    gait: str = "static_walk"  # the commanded gait, a key of ``gaits``
    frequency: float = 0.8  # [Hz] gait cycles per second
    swing_height: float = 0.08  # [m] h_max
    stand_when_zero_command: bool = True  # a zero base command switches that env to the stand gait
    gaits: dict[str, GaitShapeCfg] = field(default_factory=_default_gaits)  # the gait table (one, also deploy's)

    def __post_init__(self) -> None:
        if self.gait not in self.gaits:
            raise ValueError(f"env.commands.gait.gait: unknown gait '{self.gait}'; valid: {sorted(self.gaits)}")


@dataclass(frozen=True)
class CommandTermCfg:
    """A further command term (envs.mdp.commands.manager): a class, by its name in ``envs.mdp.commands`` or as
    ``"package.module:Class"``, built as ``Class(num_envs, dt, gen, device, **params)``."""

    cls: str
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CommandsCfg:
    ee: EeCommandCfg = EeCommandCfg()
    base_velocity: BaseVelocityCfg = BaseVelocityCfg()
    gait: GaitCfg = GaitCfg()
    # further command terms by name, stepped after the three above in this order; the policy observes one
    # with the observation term ``command`` (params: {term: <name>})
    terms: dict[str, CommandTermCfg] = field(default_factory=dict)


@dataclass(frozen=True)
class ObservationTermCfg:
    """One observation term: a function of envs.mdp.observations (None: the term's name) and its parameters;
    its size is inferred from its output."""

    func: str | None = None
    params: dict[str, Any] = field(default_factory=dict)


def _default_observation_groups() -> dict[str, dict[str, ObservationTermCfg]]:
    # the paper's teacher observations (table 4), in this order
    policy = ("joint_pos_history", "projected_gravity", "base_lin_vel", "base_ang_vel", "joint_pos", "joint_vel",
              "actions", "base_velocity_command", "ee_twist_command", "ee_goal_pose_command", "swing_height_command")
    privileged = ("feet_contact", "feet_friction", "feet_air_time", "base_wrench", "base_push", "base_mass",
                  "ee_wrench", "ee_mass")
    return {"policy": {n: ObservationTermCfg() for n in policy},
            "privileged": {n: ObservationTermCfg() for n in privileged}}


@dataclass(frozen=True)
class ObservationsCfg:
    # observation groups (the actor and critics pick groups, train.obs_groups): group -> ordered terms
    groups: dict[str, dict[str, ObservationTermCfg]] = field(default_factory=_default_observation_groups)
    history_length: int = 4  # previous joint-position steps kept (read by the joint_pos_history term)
    noise: bool = False  # add the student noise U(+-range) of noise_ranges (terms of `policy`) (distillation)
    clean_copy: bool = False  # also expose `policy_clean` (noise-free `policy`, for the teacher)
    noise_ranges: dict[str, float] = field(
        default_factory=lambda: {
            "joint_pos_history": 0.01,
            "projected_gravity": 0.01,
            "base_lin_vel": 0.01,
            "base_ang_vel": 0.1,
            "joint_pos": 0.01,
            "joint_vel": 0.2,
        }
    )
    noise_scale: float = 1.0  # multiplies every noise range (robustness evaluations)
    # the `policy` group is required (the actor's); noise_ranges name its terms
    push_report_s: float = 0.5  # [s] the privileged push velocity is reported this long after a push
    #                              (0: never, the evaluation's pushes without the privileged observation)

    def __post_init__(self) -> None:
        if "policy" not in self.groups:
            raise ValueError(f"env.observations.groups needs a 'policy' group (the actor's), got {list(self.groups)}")
        if self.history_length < 1:
            raise ValueError(f"env.observations.history_length must be >= 1, got {self.history_length}")
        unknown = sorted(set(self.noise_ranges) - set(self.groups["policy"]))
        if unknown:
            raise ValueError(f"env.observations.noise_ranges: {unknown} are not terms of the policy group "
                             f"{list(self.groups['policy'])}")


@dataclass(frozen=True)
class RewardTermCfg:
    weight: float
    func: str | None = None  # function in envs.mdp.rewards; None: the term's name
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RewardGroupCfg:
    """One reward group = one critic. ``scale`` multiplies every term of the group (sweeps)."""

    terms: dict[str, RewardTermCfg]
    scale: float = 1.0


# ----------------------------------------------------------------- terms and the settings that set them
# Terminations and randomization are term lists (``terms``: name -> function, parameters and the manager's own
# fields, as the reward terms) whose default terms take some parameters from the section's settings: those
# settings are the short form of the default terms (``env.terminations.min_base_height: 0.4`` sets the
# term base_height's min_height), the one place each such parameter is set. A row (setting, term, target) of a
# section's table sets the target of that term when it is listed: ``LISTED``, a setting of false or null leaves
# the term out; the name of a field of the term's config (``interval_range_s``); otherwise a parameter. A term
# listed under another name sets all its parameters itself.
LISTED = "listed"


def check_steps_range(steps, where: str) -> None:
    """A [low, high] range of whole control steps with 0 <= low <= high; a one-line error naming ``where``."""
    if not 0 <= steps[0] <= steps[1]:
        raise ValueError(f"{where} must be [low, high] with 0 <= low <= high, got {list(steps)}")


def with_settings(section: str, settings: Any, table: tuple[tuple[str, str, str], ...]) -> dict[str, Any]:
    """``settings.terms`` with the settings of ``table`` applied (in order); a listed term that sets such a target
    itself is an error naming the setting to use."""
    out = dict(settings.terms)
    for setting, name, target in table:
        term = out.get(name)
        if term is None:
            continue
        value = getattr(settings, setting)
        if target == LISTED:
            if value is None or value is False:
                del out[name]
            continue
        is_field = target in {f.name for f in fields(term)}
        if (getattr(term, target) is not None) if is_field else (target in term.params):
            path = f"env.{section}.terms.{name}.{target if is_field else 'params.' + target}"
            raise ValueError(f"{path} is set by env.{section}.{setting}: set that instead (or list the term under "
                             f"another name)")
        changed = {target: value} if is_field else {"params": {**term.params, target: value}}
        out[name] = replace(term, **changed)
    return out


@dataclass(frozen=True)
class TerminationTermCfg:
    """One termination term: a function of envs.mdp.terminations (None: the term's name) returning (N,) bool,
    its parameters, and whether it is a time-out (a truncation, which every critic bootstraps; the rewards'
    ``is_terminated`` does not count it) rather than a termination."""

    func: str | None = None
    params: dict[str, Any] = field(default_factory=dict)
    time_out: bool = False


def _default_termination_terms() -> dict[str, TerminationTermCfg]:
    return {"torso_contact": TerminationTermCfg(), "base_tilt": TerminationTermCfg(),
            "base_height": TerminationTermCfg(), "time_out": TerminationTermCfg(time_out=True)}


TERMINATION_SETTINGS = (  # (setting, term, target): the short form of the default terms
    ("torso_contact", "torso_contact", LISTED),
    ("contact_force", "torso_contact", "threshold"),
    ("max_roll_pitch", "base_tilt", "max_roll_pitch"),
    ("min_base_height", "base_height", "min_height"),
)


@dataclass(frozen=True)
class TerminationsCfg:
    """The episode ends when a term is true (envs.mdp.terminations): a fall for the others, a truncation for the
    time-out terms. The settings after ``terms`` set the default terms' parameters (TERMINATION_SETTINGS)."""

    terms: dict[str, TerminationTermCfg] = field(default_factory=_default_termination_terms)
    torso_contact: bool = True  # torso_contact is listed: the torso touching the ground terminates
    max_roll_pitch: float = 1.0  # [rad] base_tilt: |roll| or |pitch| beyond terminates
    min_base_height: float = 0.25  # [m] base_height: torso below this height above the ground terminates (the
    #                                final value of a curriculum ramp, see CurriculumCfg.min_base_height_start)
    contact_force: float = 1.0  # [N] a contact counts when its force norm exceeds this (the feet's contact
    #                             timers, mdp.buffers, and torso_contact's threshold)

    def __post_init__(self) -> None:
        self.effective_terms()

    def effective_terms(self) -> dict[str, TerminationTermCfg]:
        """The terms with the settings applied, in order: what the termination manager builds."""
        return with_settings("terminations", self, TERMINATION_SETTINGS)


@dataclass(frozen=True)
class EventTermCfg:
    """One randomization term: a function or class of envs.mdp.randomization (None: the term's name), when it
    runs, and its parameters. ``mode``:
        startup     once for every env, when the env is built
        reset       for the envs that start an episode (stage 7), before their initial state is drawn: what
                    the new state is computed with (masses, friction) and the disturbance timers
        post_reset  for those envs after their new state is set and the action pipeline reset (its delay line
                    holds the new joint positions): the action latency
        interval    per env when its timer runs out, at stage 1 of the control step nearest (within dt / 2);
                    the time to the next run ~ U(interval_range_s), drawn at the env's reset and after each run
        step        every control step for every env (stage 1): disturbances that keep timers of their own
    """

    mode: Literal["startup", "reset", "post_reset", "interval", "step"]
    func: str | None = None
    params: dict[str, Any] = field(default_factory=dict)
    interval_range_s: Range | None = None  # [s] interval mode: the time between two runs

    def check(self, where: str) -> None:
        """The interval mode has an interval range (0 <= low <= high), the others none."""
        if self.mode != "interval":
            if self.interval_range_s is not None:
                raise ValueError(f"{where}.interval_range_s is for the interval mode, not {self.mode}")
        elif self.interval_range_s is None or not 0.0 <= self.interval_range_s[0] <= self.interval_range_s[1]:
            raise ValueError(f"{where}.interval_range_s must be [low, high] [s] with 0 <= low <= high for the "
                             f"interval mode, got {self.interval_range_s}")


def _default_event_terms() -> dict[str, EventTermCfg]:
    # the order is that of their draws from the env's generator at a reset and in a step
    return {"foot_friction": EventTermCfg("reset"), "ee_payload": EventTermCfg("reset"),
            "torso_mass": EventTermCfg("reset"), "torso_wrench": EventTermCfg("step", func="TorsoWrench"),
            "ee_force": EventTermCfg("step", func="EeForce"), "push": EventTermCfg("interval"),
            "action_latency": EventTermCfg("post_reset", func="ActionLatency")}


RANDOMIZATION_SETTINGS = (  # (setting, term, target): the short form of the default terms
    ("foot_friction", "foot_friction", "static_range"),
    ("foot_dynamic_friction", "foot_friction", "dynamic_range"),
    ("ee_mass", "ee_payload", "mass_range"),
    ("ee_mass_zero_prob", "ee_payload", "zero_probability"),
    ("torso_mass_delta", "torso_mass", "delta_range"),
    ("torso_force", "torso_wrench", "force"),
    ("torso_torque", "torso_wrench", "torque"),
    ("wrench_on_range", "torso_wrench", "on_range_s"),
    ("wrench_off_range", "torso_wrench", "off_range_s"),
    ("ee_force", "ee_force", "force"),
    ("wrench_on_range", "ee_force", "on_range_s"),
    ("wrench_off_range", "ee_force", "off_range_s"),
    ("push_lin_vel", "push", "lin_vel"),
    ("push_ang_vel", "push", "ang_vel"),
    ("push_lin_speed", "push", "lin_speed"),
    ("push_interval_range", "push", "interval_range_s"),
    ("latency_steps", "action_latency", LISTED),
    ("latency_steps", "action_latency", "steps"),
)


@dataclass(frozen=True)
class RandomizationCfg:
    """Domain randomization (docs/design.md, "Domain randomization") as terms (envs.mdp.randomization); ranges
    are U(low, high), symmetric ones U(-x, x) per axis. The settings after ``terms`` set the default terms'
    parameters (RANDOMIZATION_SETTINGS)."""

    enabled: bool = True  # false: no randomization term runs (the evaluation's)
    terms: dict[str, EventTermCfg] = field(default_factory=_default_event_terms)
    # foot_friction: static friction, per foot, at reset (MuJoCo's one sliding friction; the feet have contact
    # priority, so it is the foot-ground friction); null keeps the model's (0.8)
    foot_friction: Range | None = (0.5, 1.2)
    foot_dynamic_friction: Range | None = (0.3, 1.2)  # recorded only (MuJoCo has no separate dynamic
    #                                                    friction); null: equal to the static one
    torso_mass_delta: Range = (-10.0, 10.0)  # [kg] torso_mass: added to the torso at reset
    ee_mass: Range = (0.0, 1.8)  # [kg] ee_payload: at the EE at reset (its weight is never gravity-compensated)
    # probability that an episode carries no payload at all (m_ee = 0, the robot the evaluation runs) instead of
    # a draw from ee_mass: a prior for a policy that must infer the payload (the student)
    ee_mass_zero_prob: float = 0.0
    torso_force: float = 50.0  # [N] torso_wrench: per axis, world frame, during "on" intervals
    torso_torque: float = 20.0  # [N m] per axis
    ee_force: float = 3.0  # [N] ee_force: per axis
    wrench_on_range: Range = (1.0, 3.0)  # [s] both wrenches: a disturbance lasts this long
    wrench_off_range: Range = (1.0, 5.0)  # [s] then pauses this long
    push_lin_vel: float = 0.2  # [m/s] push: per axis, a velocity change of the torso
    push_ang_vel: float = 0.2  # [rad/s] per axis
    # [m/s] when set, every push is a horizontal velocity change of exactly this size in a uniformly random
    # direction (instead of U(+-push_lin_vel) per axis): the evaluation's pushes of a given size
    push_lin_speed: float | None = None
    push_interval_range: Range = (4.0, 8.0)  # [s] between pushes (the push term's interval_range_s)
    # action_latency: extra action latency per env, U{low..high} whole control steps drawn at reset and added to
    # env.actions.latency_steps (null: the term is left out, the paper's): the delay of real drives, so the
    # policy learns it
    latency_steps: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        if not 0.0 <= self.ee_mass_zero_prob <= 1.0:
            raise ValueError(f"env.randomization.ee_mass_zero_prob must be in [0, 1], got {self.ee_mass_zero_prob}")
        if self.latency_steps is not None:
            check_steps_range(self.latency_steps, "env.randomization.latency_steps")
        for name, term in self.effective_terms().items():
            term.check(f"env.randomization.terms.{name}")

    def effective_terms(self) -> dict[str, EventTermCfg]:
        """The terms with the settings applied, in order: what the randomization manager builds."""
        return with_settings("randomization", self, RANDOMIZATION_SETTINGS)


@dataclass(frozen=True)
class TerrainCfg:
    type: Literal["plane", "rough"] = "rough"
    num_levels: int = 5  # difficulty rows; level 0 is flat
    num_tiles: int = 6  # tiles per level (columns)
    tile_size: float = 8.0  # [m]
    resolution: float = 0.1  # [m] heightfield cell size
    max_bump_height: float = 0.05  # [m] random bumps (peak to peak) at the hardest level
    max_slope: float = 0.12  # [rad] gentle slope at the hardest level
    curriculum: bool = True  # move envs between levels by their base-velocity tracking
    init_max_level: int = 0  # envs start on levels U{0..init_max_level}
    promote_error: float = 0.1  # [m/s] mean base velocity error below this moves an env up
    demote_error: float = 0.2  # [m/s] above this (or a fall) moves it down
    # an evaluation ground: every tile is level fixed_level's ground (difficulty fixed_level / (num_levels - 1))
    # and every env spawns on the middle row, so a walk in any direction stays on it; no curriculum moves
    fixed_level: int | None = None

    def __post_init__(self) -> None:
        if self.fixed_level is not None and not 0 <= self.fixed_level < self.num_levels:
            raise ValueError(f"env.terrain.fixed_level must be a level in 0..{self.num_levels - 1} "
                             f"(env.terrain.num_levels = {self.num_levels}), got {self.fixed_level}")


@dataclass(frozen=True)
class RewardChangeCfg:
    """From learning iteration ``iteration`` on, the reward term ``term`` ("<group>/<name>") has the weight
    ``weight`` (null: unchanged) and ``params`` merged over its configured ones (a reward curriculum)."""

    iteration: int
    term: str
    weight: float | None = None
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CommandChangeCfg:
    """From learning iteration ``iteration`` on, the command ``command`` (ee | base_velocity) has ``params``
    over its configured settings (a command curriculum, e.g. EE goals further away); draws after the change
    use them."""

    iteration: int
    command: Literal["ee", "base_velocity"]
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CurriculumCfg:
    command_frame: Literal["base", "control", "mixture", "curriculum"] = "curriculum"
    switch_iteration: int = 3000  # `curriculum`: base frame until this learning iteration, then control
    mixture_fraction: float = 0.5  # `mixture`: fraction of envs commanded in the control frame
    # torso-height termination ramp (the min_height of the termination term base_height): None keeps
    # terminations.min_base_height throughout; a height [m] starts the termination there and raises it linearly
    # to terminations.min_base_height between the learning iterations min_base_height_iterations (first, last)
    min_base_height_start: float | None = None
    min_base_height_iterations: tuple[int, int] = (0, 1)
    # reward changes by learning iteration, applied in iteration order (later ones win)
    reward_changes: tuple[RewardChangeCfg, ...] = ()
    command_changes: tuple[CommandChangeCfg, ...] = ()


@dataclass(frozen=True)
class EnvCfg:
    rewards: dict[str, RewardGroupCfg]
    sim: SimCfg = SimCfg()
    robot: RobotCfg = RobotCfg()
    actions: ActionsCfg = ActionsCfg()
    commands: CommandsCfg = CommandsCfg()
    observations: ObservationsCfg = ObservationsCfg()
    terminations: TerminationsCfg = TerminationsCfg()
    randomization: RandomizationCfg = RandomizationCfg()
    terrain: TerrainCfg = TerrainCfg()
    curriculum: CurriculumCfg = CurriculumCfg()

    def __post_init__(self) -> None:
        if self.actions.latency_substeps >= self.sim.decimation:
            raise ValueError(f"env.actions.latency_substeps must be < env.sim.decimation = {self.sim.decimation} "
                             f"(a longer delay is latency_steps), got {self.actions.latency_substeps}")

