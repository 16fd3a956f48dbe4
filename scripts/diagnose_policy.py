"""Why does a policy track (or not)? Posture and tracking of a checkpoint, in two rollouts.

    python scripts/diagnose_policy.py --checkpoint logs/anymal_d_arm_stand_cpu/<run>/model_<it>.pt
    python scripts/diagnose_policy.py --run <run> --every 1.0 --train-envs 64 --train-seconds 20

0. (no rollout) The exploration noise a PPO policy trains with, per joint: its Gaussian's std
   sigma_i in action units and in joint radians, s_i sigma_i / sigma_a (s_i the joint's action scale): the
   white noise on every joint target of every training step. A noise of 0.1-0.2 rad on the arm is a
   centimetre-scale EE shake in training that the precision and velocity kernels then score.
1. The standing evaluation runs (linear, circle, semicircle of ``play.py``), one line per run every
   ``--every`` seconds: time, EE orientation error dtheta [deg] and position error dr [m] against the
   desired pose, torso height h [m], roll and pitch [rad], the six arm joints [rad], and whether it fell.
2. The training commands (sampled goals, no evaluation trajectory) on ``--train-envs`` envs for
   ``--train-seconds``: mean and median orientation and position error against the waypoint, the mean
   orientation error against the goal, the mean torso height, and the fraction of steps each arm joint
   spends within 0.02 rad of a limit, the fraction of steps each joint's action lies beyond the action clamp
   (|a| > c sigma_a, c the joint's clamp: it moves nothing there, so no reward pulls it back and its noise
   grows); and the EE-goal distance of the steps 0.5 s or more into a hold (the share within 20 and 50 mm, the
   median; all, goals behind the shoulder, goals 0.8 m or more from it). A
   gap between 1 and 2 means the evaluation leaves the training distribution; a large 2 means the policy has
   not learned it.
3. (a task with base-velocity commands) The gait under a fixed base command ``--gait-command`` on the same
   envs and seconds (the first second skipped): the measured base velocity against it, the torso height, per
   foot the fraction of steps in contact (force above the MDP's contact threshold) against the commanded
   stance fraction, the fraction of commanded swing steps with the foot unloaded and of stance steps loaded,
   the mean horizontal speed of a foot in contact (slip) and its highest point. A foot that never leaves the
   ground, or one that drags in its swing, shows here long before the tracking error says why.

4. Where the EE error comes from (``--anatomy-starts`` starts of each ``--anatomy-suites`` run, standing and,
   for a task with base-velocity commands, walking): per run the EE's time-mean offset from the desired pose
   in T (x, y, z [mm]) and its norm, the RMS of the error about that mean (what varies in time), the torso's
   roll/pitch rate RMS [rad/s], the RMS of the EE speed in T [m/s] and the frequency with the most power in
   it [Hz]. A large offset with a small variation is a static error (a steady state off the target); a large
   variation at the gait's footfall frequency with a high torso rate is the torso shaking the arm.

``--stochastic`` acts with samples of the policy's Gaussian (its learned std, as in training; seeded by
``--seed``) instead of its mean, the deterministic action every evaluation uses: a policy whose torso stands
only under its training noise sinks in 1 and 2 without it and stands with it
(docs/experiments/stand_recipe_v9.md). ``--parts`` runs a subset (e.g. ``--parts 2``). The config is the run's
(``multicritic_ppo.runs.run_config``, overrides on top) and the checkpoint's iteration sets the curricula, as
in ``play.py``.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402

from evaluation import commands_base_velocity, make_env, resolve_checkpoint  # noqa: E402
from evaluation import load as load_checkpoint  # noqa: E402


LIMIT_MARGIN = 0.02  # [rad] a joint this close to a limit counts as on it


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--checkpoint", help="a model_<it>.pt file")
    src.add_argument("--run", help="a run folder (its latest checkpoint)")
    p.add_argument("--every", type=float, default=3.0, help="seconds between the lines of part 1")
    p.add_argument("--max-duration", type=float, help="cut the evaluation runs after this many seconds")
    p.add_argument("--train-envs", type=int, default=64)
    p.add_argument("--train-seconds", type=float, default=20.0)
    p.add_argument("--gait-command", default="0.2,0,0", help="part 3: the base command v_x,v_y,w_z [m/s, rad/s]")
    p.add_argument("--anatomy-suites", default="rotation,linear", help="part 4: the evaluation suites it runs")
    p.add_argument("--anatomy-starts", type=int, default=4, help="part 4: random starts per run")
    p.add_argument("--parts", default="0,1,2,3,4", help="the parts to run, e.g. 2 or 2,4")
    p.add_argument("--stochastic", action="store_true",
                   help="act with samples of the policy's distribution (its training noise), not its mean")
    p.add_argument("--seed", type=int, default=0, help="torch's seed for --stochastic's samples")
    p.add_argument("overrides", nargs="*", help="dotted overrides of the run's config")
    return p.parse_args(argv)


def load(args):
    """(policy, task config, iteration, runner) of the checkpoint, as play.py loads them (``evaluation.load``);
    with ``args.stochastic`` the policy samples its actions (``sampling_policy``)."""
    loaded = load_checkpoint(resolve_checkpoint(args.run, args.checkpoint), overrides=args.overrides)
    policy = loaded.policy
    if args.stochastic:
        torch.manual_seed(args.seed)
        policy = sampling_policy(loaded.runner)
    return policy, loaded.cfg, loaded.iteration, loaded.runner


def action_noise(runner) -> list[str]:
    """Part 0: per joint, the PPO actor's std sigma_i [action units] and s_i sigma_i / sigma_a [rad] (the
    joint-target noise of a training step); nothing for a distilled student (it is trained without noise)."""
    dist = getattr(getattr(runner.alg, "actor", None), "distribution", None)
    state_independent = dist is not None and (hasattr(dist, "std_param") or hasattr(dist, "log_std_param"))
    if not state_independent:  # a student, or a std that depends on the observation
        return []
    env = runner.env.env
    with torch.no_grad():
        dist.update(torch.zeros(1, env.num_actions))  # rsl-rl's own clamp of its std parameter
        std = dist.std[0]
    rad = env.action.scale * std / env.action.sigma
    names = env.robot_desc.joint_names
    width = max(len(n) for n in names)
    return ["action noise (the actor's std: action units, joint radians)",
            *(f"  {n:<{width}s} {a:.4f}  {r:.4f} rad" for n, a, r in zip(names, std.tolist(), rad.tolist()))]


def sampling_policy(runner):
    """obs -> a ~ N(mu(obs), sigma^2): the actor's own training-time sampling (rsl-rl's stochastic output)."""
    return functools.partial(runner.alg.get_policy(), stochastic_output=True)


def posture(robot, b: int, arm_ids) -> str:
    from envs import lie

    roll, pitch = lie.roll_pitch(robot.base_quat_w[b:b + 1])[0].tolist()
    arm = " ".join(f"{q:+.2f}" for q in robot.joint_pos[b, arm_ids].tolist())
    return f"h {float(robot.base_height[b]):.3f} roll {roll:+.2f} pitch {pitch:+.2f} arm [{arm}]"


def evaluation_runs(policy, cfg, iteration: int, every: float, max_duration: float | None) -> list[str]:
    """Part 1: lines per run, sampled every ``every`` s of the evaluation rollout."""
    from envs import lie
    from envs.eval import build_runs, rollout

    runs = build_runs(["linear", "circle", "semicircle"], ["standing"])
    env = make_env(cfg, len(runs), "cpu", iteration)
    stride = max(int(round(every / env.step_dt)), 1)
    samples: list[tuple[float, list[str]]] = []

    def on_step(k, pos_des, quat_des):
        if (k + 1) % stride == 0:
            r = env.robot
            dtheta = lie.quat_angle(r.ee_quat_t, quat_des) * (180.0 / math.pi)
            dr = (r.ee_pos_t - pos_des).norm(dim=-1)
            samples.append(((k + 1) * env.step_dt, [f"dtheta {float(dtheta[b]):5.1f} dr {float(dr[b]):.3f} "
                                                    f"{posture(r, b, env.scene.joint_ids('arm'))}" for b in range(len(runs))]))

    trace = rollout(env, policy, runs, max_duration, progress=False, on_step=on_step)
    lines = [f"evaluation runs (torso-height termination {env.curriculum.min_base_height:.3f} m)"]
    for b, run in enumerate(runs):
        lines.append(f"{run.name}: {'fell' if bool(trace.fell[b]) else 'no fall'}")
        lines += [f"  t {t:5.1f}  {row[b]}" for t, row in samples]
    return lines


def training_commands(policy, cfg, iteration: int, num_envs: int, seconds: float) -> list[str]:
    """Part 2: tracking and joint-limit statistics under the training commands, the share of steps each joint's
    action lies beyond the action clamp (where it moves nothing, so no reward's gradient reaches it and the
    entropy bonus alone sets its noise), and how close the EE gets to the goals it holds (``settled_holds``)."""
    from envs import lie

    env = make_env(cfg, num_envs, "cpu", iteration)
    env.reset()
    obs = env.refresh_commands()
    wp_angle, wp_dist, goal_angle, height, on_limit, holds, beyond = [], [], [], [], [], [], []
    for _ in range(max(int(seconds / env.step_dt), 1)):
        with torch.inference_mode():
            actions = policy(obs)
            obs = env.step(actions)[0]
        beyond.append(actions.abs() > env.action.sigma * env.action.clamp)  # moves its joint no further than the edge
        r, ee = env.robot, env.commands.ee
        wp_angle.append(lie.quat_angle(r.ee_quat_t, ee.waypoint_quat))
        wp_dist.append((r.ee_pos_t - ee.waypoint_pos).norm(dim=-1))
        goal_angle.append(lie.quat_angle(r.ee_quat_t, ee.goal_quat))
        height.append(r.base_height.clone())
        arm = env.scene.joint_ids("arm")
        q, lo, hi = r.joint_pos[:, arm], env.scene.joint_lower[arm], env.scene.joint_upper[arm]
        on_limit.append((q < lo + LIMIT_MARGIN) | (q > hi - LIMIT_MARGIN))
        settled = ee.elapsed > ee.duration + SETTLE_TIME
        holds.append(torch.cat(((r.ee_pos_t - ee.goal_pos).norm(dim=-1, keepdim=True), ee.goal_pos,
                                (ee.goal_pos - ee.shoulder_t).norm(dim=-1, keepdim=True)), dim=-1)[settled])
    deg = 180.0 / math.pi
    wp_angle, wp_dist = torch.stack(wp_angle) * deg, torch.stack(wp_dist)
    limit = torch.stack(on_limit).float().mean(dim=(0, 1))
    return [f"training commands ({num_envs} envs, {seconds:g} s)",
            f"  waypoint dtheta mean {wp_angle.mean():.1f} median {wp_angle.median():.1f} deg; "
            f"dr mean {wp_dist.mean():.3f} median {wp_dist.median():.3f} m",
            f"  goal dtheta mean {torch.stack(goal_angle).mean() * deg:.1f} deg; torso height mean "
            f"{torch.stack(height).mean():.3f} m",
            "  fraction of steps on a limit, arm joints 1-6: " + " ".join(f"{x:.3f}" for x in limit.tolist()),
            "  fraction of steps with the action beyond the clamp (|a| > c sigma_a): " + " ".join(
                f"{name} {x:.2f}" for name, x in zip(env.robot_desc.joint_names,
                                                    torch.stack(beyond).float().mean(dim=(0, 1)).tolist())),
            *settled_holds(torch.cat(holds))]


SETTLE_TIME = 0.5  # [s] into a hold before its EE-goal distance counts


def settled_holds(holds: torch.Tensor) -> list[str]:
    """Lines on the EE-goal distance d of the steps at least SETTLE_TIME into a hold, ``holds`` (K, 5) =
    (d, goal x y z in T, goal distance from the shoulder): the share within 20 and 50 mm and the median, over
    all and by where the goal is (behind the shoulder, x < 0 in T; 0.8 m or more from the shoulder)."""
    if not len(holds):
        return ["  settled holds: none"]
    d, goal_x, reach = holds[:, 0], holds[:, 1], holds[:, 4]

    def line(name: str, m: torch.Tensor) -> str:
        if not m.any():
            return f"  {name}: none"
        x = d[m]
        return (f"  {name}: {m.float().mean():.3f} of the steps; within 20 mm {(x < 0.02).float().mean():.3f}, "
                f"within 50 mm {(x < 0.05).float().mean():.3f}, median {x.median() * 1000:.0f} mm")

    all_ = torch.ones_like(d, dtype=torch.bool)
    return [f"  settled holds ({SETTLE_TIME:g} s after the goal is reached, {len(d)} env steps), EE-goal distance:",
            line("all", all_), line("goal behind the shoulder (x < 0)", goal_x < 0),
            line("goal >= 0.8 m from the shoulder", reach >= 0.8)]


def gait(policy, cfg, iteration: int, num_envs: int, seconds: float, command: list[float]) -> list[str]:
    """Part 3: contact timing, foot loading and slip, and base velocity under a fixed base command."""

    env = make_env(cfg, num_envs, "cpu", iteration)
    env.reset()
    env.commands.base_velocity.fixed = torch.tensor(command)
    obs = env.refresh_commands()
    skip = int(round(1.0 / env.step_dt))
    rec = {k: [] for k in ("v", "h", "contact", "desired", "slip", "height")}
    for k in range(max(int(seconds / env.step_dt), skip + 1)):
        with torch.inference_mode():
            obs = env.step(policy(obs))[0]
        if k < skip:
            continue
        r = env.robot
        rec["v"].append(torch.cat([r.base_lin_vel_b[:, :2], r.base_ang_vel_b[:, 2:]], dim=-1))
        rec["h"].append(r.base_height.clone())
        rec["contact"].append((r.foot_force_w[..., 2] > env.buffers.contact_force).float())
        rec["desired"].append(env.commands.gait.desired_contact.clone())
        rec["slip"].append(r.foot_vel_w[..., :2].norm(dim=-1))
        rec["height"].append(r.foot_height.clone())
    R = {k: torch.stack(v) for k, v in rec.items()}  # (T, N, ...)
    c, d = R["contact"], R["desired"]
    per_foot = lambda x: " ".join(f"{v:.2f}" for v in x.tolist())  # noqa: E731
    feet = " ".join(env.robot_desc.feet)
    return [f"gait under the base command {command} ({num_envs} envs, {seconds:g} s, the first 1 s skipped; "
            f"feet {feet})",
            f"  base v_x v_y w_z mean {per_foot(R['v'].mean(dim=(0, 1)))}; torso height mean {R['h'].mean():.3f} m",
            f"  in contact {per_foot(c.mean(dim=(0, 1)))}; commanded stance {per_foot(d.mean(dim=(0, 1)))}",
            f"  swing steps unloaded {per_foot(((1 - c) * (1 - d)).sum(dim=(0, 1)) / (1 - d).sum(dim=(0, 1)).clamp(min=1))};"
            f" stance steps loaded {per_foot((c * d).sum(dim=(0, 1)) / d.sum(dim=(0, 1)).clamp(min=1))}",
            f"  slip in contact {per_foot((R['slip'] * c).sum(dim=(0, 1)) / c.sum(dim=(0, 1)).clamp(min=1))} m/s; "
            f"highest foot point {per_foot(R['height'].amax(dim=0).mean(dim=0))} m"]


def offset_and_variation(err: torch.Tensor, valid: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Split errors ``err`` (T, B, 3) over the ``valid`` steps (T, B) of each run b into
        offset_b = mean_k e_k,   variation_b = sqrt(mean_k |e_k - offset_b|^2),   rms_b = sqrt(mean_k |e_k|^2)
    (rms^2 = |offset|^2 + variation^2); a run without a valid step gives zeros."""
    w = valid.float().unsqueeze(-1)
    n = w.sum(0).clamp_min(1.0)  # (B, 1)
    offset = (err * w).sum(0) / n
    variation = ((((err - offset) ** 2) * w).sum(0) / n).sum(-1).sqrt()
    rms = (((err ** 2) * w).sum(0) / n).sum(-1).sqrt()
    return offset, variation, rms


def peak_frequency(x: torch.Tensor, dt: float) -> float:
    """The frequency [Hz] of the largest non-constant Fourier component of the samples ``x`` (K,) taken every dt."""
    if len(x) < 4:
        return float("nan")
    power = torch.fft.rfft(x - x.mean()).abs()
    power[0] = 0.0
    return float(torch.fft.rfftfreq(len(x), dt)[int(power.argmax())])


def error_anatomy(policy, cfg, iteration: int, suites: list[str], starts: int, max_duration: float | None) -> list[str]:
    """Part 4: the EE error of the evaluation runs split into a static offset and a time-varying part, beside
    the torso's roll/pitch rate and the EE's speed in T."""
    from envs.eval import build_runs, rollout, with_starts
    from envs.eval.metrics import mean_rmse

    states = ["standing", "walking"] if commands_base_velocity(cfg) else ["standing"]
    lines = [f"EE error anatomy ({starts} starts per run; offset x y z [mm] in T, |offset|, variation and rms [mm], "
             "torso roll/pitch rate rms [rad/s], EE speed in T rms [m/s] and its peak frequency [Hz])"]
    for state in states:
        runs = with_starts(build_runs(suites, [state]), starts)
        env = make_env(cfg, len(runs), "cpu", iteration)
        rate = []
        trace = rollout(env, policy, runs, max_duration, progress=False, seed=cfg.env.sim.seed,
                        on_step=lambda k, *_: rate.append(env.robot.base_ang_vel_b[:, :2].norm(dim=-1).clone()))
        offset, variation, rms = offset_and_variation(trace.pos - trace.pos_des, trace.scored)
        valid = trace.scored[1:] & trace.scored[:-1]  # both ends of a finite difference scored
        speed = ((trace.pos[1:] - trace.pos[:-1]) / trace.dt).norm(dim=-1)  # (T-1, B)
        rate_rms = mean_rmse(torch.stack(rate)[1:], valid)[1]
        speed_rms = mean_rmse(speed, valid)[1]
        for name in dict.fromkeys(r.name for r in runs):
            ids = [b for b, r in enumerate(runs) if r.name == name]
            o = offset[ids].mean(0) * 1000
            peak = sum(peak_frequency(speed[valid[:, b], b], trace.dt) for b in ids) / len(ids)
            lines.append(f"  {name}: offset {o[0]:+6.1f} {o[1]:+6.1f} {o[2]:+6.1f} |offset| "
                         f"{offset[ids].norm(dim=-1).mean() * 1000:5.1f} variation {variation[ids].mean() * 1000:5.1f} "
                         f"rms {rms[ids].mean() * 1000:5.1f}; torso rate {rate_rms[ids].mean():.3f}; EE speed "
                         f"{speed_rms[ids].mean():.3f} peak {peak:.2f}")
    return lines


def main(argv=None) -> list[str]:
    args = parse_args(argv)
    parts = {p.strip() for p in args.parts.split(",")}
    if not parts or parts - {"0", "1", "2", "3", "4"}:
        sys.exit(f"error: --parts takes a comma-separated subset of 0,1,2,3,4, got '{args.parts}'")
    policy, cfg, iteration, runner = load(args)

    lines = [f"iteration {iteration}"]
    if "0" in parts:
        lines += action_noise(runner)
    if "1" in parts:
        lines += evaluation_runs(policy, cfg, iteration, args.every, args.max_duration)
    if "2" in parts:
        lines += training_commands(policy, cfg, iteration, args.train_envs, args.train_seconds)
    if "3" in parts and commands_base_velocity(cfg):
        command = [float(x) for x in args.gait_command.split(",")]
        if len(command) != 3:
            sys.exit(f"error: --gait-command takes v_x,v_y,w_z, got '{args.gait_command}'")
        lines += gait(policy, cfg, iteration, args.train_envs, args.train_seconds, command)
    if "4" in parts:
        lines += error_anatomy(policy, cfg, iteration, args.anatomy_suites.split(","), args.anatomy_starts,
                               args.max_duration)
    print("\n".join(lines))
    return lines


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
