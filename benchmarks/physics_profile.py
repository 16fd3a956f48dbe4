"""Where the physics time goes: MuJoCo's own stage timers (``mjData.timer``) for this robot, on the
flat plane and the rough terrain of the training task, for standing robots (the training reset states,
targets = default pose +- 0.15 rad, new every control step) and falling ones (the same states tipped over by
90 deg about x, dropped from 0.4 m, targets +- 1.5 rad around the default pose: an untrained policy's robot
on its side, thrashing, with torso, legs and arm on the ground).

Each condition steps --robots independent MjData (one thread, the per-robot cost the batched backend
parallelises) for --seconds of simulated time at the model's timestep, and reports the microseconds per
physics substep in each stage and its share, with the mean number of contacts and constraint rows.

    python benchmarks/physics_profile.py
    python benchmarks/physics_profile.py --robots 8 --seconds 2
    python benchmarks/physics_profile.py --candidates     # physics settings: cost per control step + stance

``--candidates`` times candidate physics settings per 20 ms control step (substeps x mj_step) for
standing robots on both terrains, interleaved over --repeats rounds (medians), with the stance check of
``tests/robots/test_model.py`` at each setting: a robot at the default pose under PD on the plane, 2 s to
settle, then 5 s: torso height drift and foot slip [mm]. A setting is a candidate for the recipes only if
the stance holds (< 5 mm); the policy-level gate (sim-to-sim within 20 %) needs a policy trained with it.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

T = mujoco.mjtTimer
# (row, timers whose durations it sums); the position stage split into its parts, the rest whole
STAGES = (
    ("kinematics + inertia", (T.mjTIMER_POS_KINEMATICS, T.mjTIMER_POS_INERTIA)),
    ("collision: broad phase", (T.mjTIMER_COL_BROAD,)),
    ("collision: narrow phase", (T.mjTIMER_COL_NARROW,)),
    ("constraint build", (T.mjTIMER_POS_MAKE, T.mjTIMER_POS_PROJECT)),
    ("velocity + actuation", (T.mjTIMER_VELOCITY, T.mjTIMER_ACTUATION)),
    ("constraint solve", (T.mjTIMER_CONSTRAINT,)),
    ("integration", (T.mjTIMER_ADVANCE,)),
)


def scene(terrain: str, robots: int):
    """The training task's env on ``terrain`` (its compiled model and reset distribution)."""
    from envs.env import LocoManipEnv
    from envs.tasks import load_task

    return LocoManipEnv(load_task("anymal_d_arm", [f"env.terrain.type={terrain}", f"env.sim.num_envs={robots}"]).env)


def initial_states(env, fallen: bool) -> np.ndarray:
    import torch

    from envs import lie

    qpos = env.sample_initial_states(env.num_envs, torch.Generator().manual_seed(0))[0].clone()
    if fallen:
        n = env.num_envs
        tip = lie.quat_from_euler_xyz(torch.full((n,), np.pi / 2), torch.zeros(n), torch.zeros(n))
        qpos[:, 3:7] = lie.quat_mul(qpos[:, 3:7], tip)
        qpos[:, 2] = env.scene.terrain.height_at(qpos[:, :2]) + 0.4
    return qpos.double().numpy()


def profile(env, fallen: bool, seconds: float, seed: int) -> dict:
    model, rng = env.scene.model, np.random.default_rng(seed)
    default = env.scene.default_joint_pos.double().numpy()
    amplitude = 1.5 if fallen else 0.15
    durations = {name: 0.0 for name, _ in STAGES}
    total = contacts = rows = 0.0
    diverged = 0
    substeps = int(round(seconds / model.opt.timestep))
    for qpos in initial_states(env, fallen):
        data = mujoco.MjData(model)
        data.qpos[:] = qpos
        mujoco.mj_forward(model, data)
        for k in range(substeps):
            if k % env.decimation == 0:
                data.ctrl[:] = default + rng.uniform(-amplitude, amplitude, size=default.shape)
            mujoco.mj_step(model, data)
            contacts += data.ncon
            rows += data.nefc
        for name, timers in STAGES:
            durations[name] += sum(data.timer[t].duration for t in timers)
        total += data.timer[T.mjTIMER_STEP].duration
        diverged += int(data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0)
    n = env.num_envs * substeps
    return {"us": {k: 1e6 * v / n for k, v in durations.items()}, "step_us": 1e6 * total / n,
            "ncon": contacts / n, "nefc": rows / n, "diverged": diverged}


def feet_only_on_the_ground(model: mujoco.MjModel) -> None:
    """Only the feet touch the ground (torso, legs and arm keep touching each other): what the foot contact
    terms need, not what the torso-contact termination and the undesired-contact penalties read."""
    import robots

    feet = {model.geom(g).id for g in robots.ANYMAL_D_ARM.foot_geoms}
    for g in range(model.ngeom):
        if g not in feet and model.geom_bodyid[g] != 0:  # the robot's geoms; the ground is the world body's
            model.geom_conaffinity[g] &= ~1  # no longer the ground's (contype 1) partner
            model.geom_contype[g] &= ~1


def no_arm_body_contacts(model: mujoco.MjModel) -> None:
    """The arm collides with the ground only, not with the torso and legs (the arm links' contype bit 2)."""
    for g in range(model.ngeom):
        model.geom_contype[g] &= ~2


# name -> (timestep [s], model.opt changes[, model edit]); the control period stays 20 ms (decimation = 0.02 / dt)
PGS10 = {"solver": mujoco.mjtSolver.mjSOL_PGS, "iterations": 10}
CANDIDATES = {
    "paper: 400 Hz x 8, Newton, elliptic, impratio 100": (0.0025, {}),
    "200 Hz x 4": (0.005, {}),
    "250 Hz x 5": (0.004, {}),
    "400 Hz x 8, Newton 10 it / 5 ls": (0.0025, {"iterations": 10, "ls_iterations": 5}),
    "400 Hz x 8, Newton tol 1e-5": (0.0025, {"tolerance": 1e-5}),
    "400 Hz x 8, CG": (0.0025, {"solver": mujoco.mjtSolver.mjSOL_CG}),
    "400 Hz x 8, PGS 10 it": (0.0025, PGS10),
    "400 Hz x 8, pyramidal, impratio 1": (0.0025, {"cone": mujoco.mjtCone.mjCONE_PYRAMIDAL, "impratio": 1.0}),
    "200 Hz x 4, Newton tol 1e-5": (0.005, {"tolerance": 1e-5}),
    "200 Hz x 4, PGS 10 it (the candidate)": (0.005, PGS10),
    "200 Hz x 4, PGS 5 it": (0.005, {**PGS10, "iterations": 5}),
    "200 Hz x 4, PGS 10 it, dense Jacobian": (0.005, {**PGS10, "jacobian": mujoco.mjtJacobian.mjJAC_DENSE}),
    "200 Hz x 4, PGS 10 it, only feet touch the ground": (0.005, PGS10, feet_only_on_the_ground),
    "200 Hz x 4, PGS 10 it, no arm-body contacts": (0.005, PGS10, no_arm_body_contacts),
}
GEOM_FIELDS = ("geom_contype", "geom_conaffinity")


def configure(model: mujoco.MjModel, timestep: float, changes: dict, edit=None) -> None:
    model.opt.timestep = timestep
    for key, value in changes.items():
        setattr(model.opt, key, value)
    if edit is not None:
        edit(model)


def stance(env) -> tuple[float, float]:
    """Torso height drift and foot slip [mm] over 5 s after 2 s of settling, default pose under PD, plane."""
    model = env.scene.model
    data = mujoco.MjData(model)
    r = env.robot_desc
    data.qpos[:7] = [0, 0, r.spawn_base_height, 1, 0, 0, 0]
    data.qpos[7:] = data.ctrl[:] = r.default_joint_pos
    steps = int(round(1.0 / model.opt.timestep))
    for _ in range(2 * steps):
        mujoco.mj_step(model, data)
    h0, feet0 = data.qpos[2], np.array([data.site_xpos[model.site(f).id][:2] for f in r.foot_sites])
    drift = 0.0
    for _ in range(5 * steps):
        mujoco.mj_step(model, data)
        drift = max(drift, abs(data.qpos[2] - h0))
    slip = np.linalg.norm(np.array([data.site_xpos[model.site(f).id][:2] for f in r.foot_sites]) - feet0, axis=1)
    return 1e3 * drift, 1e3 * slip.max()


def candidates(robots: int, seconds: float, repeats: int) -> None:
    import statistics

    envs_ = {terrain: scene(terrain, robots) for terrain in ("plane", "rough")}
    nominal = {t: (e.scene.model.opt.timestep, {k: getattr(e.scene.model.opt, k) for k in
                                                 ("solver", "iterations", "ls_iterations", "tolerance", "cone",
                                                  "impratio", "jacobian")}) for t, e in envs_.items()}
    geoms = {t: {f: getattr(e.scene.model, f).copy() for f in GEOM_FIELDS} for t, e in envs_.items()}

    def restore(t):
        configure(envs_[t].scene.model, *nominal[t])
        for f, v in geoms[t].items():
            getattr(envs_[t].scene.model, f)[:] = v

    times = {(name, t): [] for name in CANDIDATES for t in envs_}
    diverged = {(name, t): 0 for name in CANDIDATES for t in envs_}
    for _ in range(repeats):
        for name, (dt, *changes) in CANDIDATES.items():
            for t, env in envs_.items():
                restore(t)
                configure(env.scene.model, dt, *changes)
                env.decimation = int(round(0.02 / dt))
                result = profile(env, False, seconds, seed=0)
                times[name, t].append(result["step_us"] * env.decimation)
                diverged[name, t] = result["diverged"]
    print("| setting | plane: us per control step | rough | speed-up plane / rough | diverged robots plane / rough "
          "| stance drift / slip [mm] |")
    print("|---|---|---|---|---|---|")
    base = {t: statistics.median(times[next(iter(CANDIDATES)), t]) for t in envs_}
    for name, (dt, *changes) in CANDIDATES.items():
        restore("plane")
        configure(envs_["plane"].scene.model, dt, *changes)
        drift, slip = stance(envs_["plane"])
        med = {t: statistics.median(times[name, t]) for t in envs_}
        print(f"| {name} | {med['plane']:.0f} | {med['rough']:.0f} | {base['plane'] / med['plane']:.2f}x / "
              f"{base['rough'] / med['rough']:.2f}x | {diverged[name, 'plane']}/{robots} / {diverged[name, 'rough']}/{robots} "
              f"| {drift:.2f} / {slip:.2f} |", flush=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--robots", type=int, default=16)
    p.add_argument("--seconds", type=float, default=3.0, help="simulated time per robot")
    p.add_argument("--candidates", action="store_true", help="time candidate physics settings instead")
    p.add_argument("--repeats", type=int, default=3, help="--candidates: interleaved rounds (medians)")
    args = p.parse_args()
    if args.candidates:
        print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, mujoco {mujoco.__version__}, "
              f"{args.robots} standing robots x {args.seconds} s per setting and terrain, one thread, "
              f"medians of {args.repeats} interleaved rounds")
        return candidates(args.robots, args.seconds, args.repeats)
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, mujoco {mujoco.__version__}, "
          f"{args.robots} robots x {args.seconds} s, one thread")
    conditions = [(terrain, state) for terrain in ("plane", "rough") for state in ("standing", "falling")]
    results = {}
    for terrain in ("plane", "rough"):
        env = scene(terrain, args.robots)
        for state in ("standing", "falling"):
            results[terrain, state] = profile(env, state == "falling", args.seconds, seed=0)
    head = " | ".join(f"{t} {s}" for t, s in conditions)
    print(f"| stage [us per substep (share)] | {head} |")
    print("|---|" + "---|" * len(conditions))
    for name, _ in STAGES:
        cells = [f"{results[c]['us'][name]:.1f} ({results[c]['us'][name] / results[c]['step_us']:.0%})" for c in conditions]
        print(f"| {name} | " + " | ".join(cells) + " |")
    print("| whole mj_step | " + " | ".join(f"{results[c]['step_us']:.1f}" for c in conditions) + " |")
    print("| contacts / constraint rows | " + " | ".join(f"{results[c]['ncon']:.1f} / {results[c]['nefc']:.0f}"
                                                     for c in conditions) + " |")


if __name__ == "__main__":
    main()
