"""Why does a policy track (or not)? Posture and tracking of a checkpoint, in two rollouts.

    python scripts/diagnose_policy.py --checkpoint logs/anymal_d_arm_stand_cpu/<run>/model_<it>.pt
    python scripts/diagnose_policy.py --run <run> --every 1.0 --train-envs 64 --train-seconds 20

1. The standing evaluation runs (linear, circle, semicircle of ``play.py``), one line per run every
   ``--every`` seconds: time, EE orientation error dtheta [deg] and position error dr [m] against the
   desired pose, torso height h [m], roll and pitch [rad], the six arm joints [rad], and whether it fell.
2. The training commands (sampled goals, no evaluation trajectory) on ``--train-envs`` envs for
   ``--train-seconds``: mean and median orientation and position error against the waypoint, the mean
   orientation error against the goal, the mean torso height, and the fraction of steps each arm joint
   spends within 0.02 rad of a limit. A gap between 1 and 2 means the evaluation leaves the training
   distribution; a large 2 means the policy has not learned it.

The config is the run's (``multicritic_ppo.runs.run_config``, overrides on top) and the checkpoint's iteration sets the
curricula, as in ``play.py``.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402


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
    p.add_argument("overrides", nargs="*", help="dotted overrides of the run's config")
    return p.parse_args(argv)


def load(args):
    """(policy, task config, iteration) of the checkpoint, as play.py loads them."""
    import play

    ns = play.parse_args(["--checkpoint" if args.checkpoint else "--run", args.checkpoint or args.run,
                          *args.overrides])
    _, _, cfg, (policy, _, iteration) = play.load_checkpoint(ns)
    return policy, cfg, iteration


def posture(robot, b: int, arm_ids) -> str:
    from envs import lie

    roll, pitch = lie.roll_pitch(robot.base_quat_w[b:b + 1])[0].tolist()
    arm = " ".join(f"{q:+.2f}" for q in robot.joint_pos[b, arm_ids].tolist())
    return f"h {float(robot.base_height[b]):.3f} roll {roll:+.2f} pitch {pitch:+.2f} arm [{arm}]"


def evaluation_runs(policy, cfg, iteration: int, every: float, max_duration: float | None) -> list[str]:
    """Part 1: lines per run, sampled every ``every`` s of the evaluation rollout."""
    import play
    from envs import lie
    from envs.eval import build_runs, rollout

    runs = build_runs(["linear", "circle", "semicircle"], ["standing"])
    env = play.make_env(cfg, len(runs), "cpu", iteration)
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
    """Part 2: tracking and joint-limit statistics under the training commands."""
    import play
    from envs import lie

    env = play.make_env(cfg, num_envs, "cpu", iteration)
    env.reset()
    obs = env.refresh_commands()
    wp_angle, wp_dist, goal_angle, height, on_limit = [], [], [], [], []
    for _ in range(max(int(seconds / env.step_dt), 1)):
        with torch.inference_mode():
            obs = env.step(policy(obs))[0]
        r, ee = env.robot, env.commands.ee
        wp_angle.append(lie.quat_angle(r.ee_quat_t, ee.waypoint_quat))
        wp_dist.append((r.ee_pos_t - ee.waypoint_pos).norm(dim=-1))
        goal_angle.append(lie.quat_angle(r.ee_quat_t, ee.goal_quat))
        height.append(r.base_height.clone())
        arm = env.scene.joint_ids("arm")
        q, lo, hi = r.joint_pos[:, arm], env.scene.joint_lower[arm], env.scene.joint_upper[arm]
        on_limit.append((q < lo + LIMIT_MARGIN) | (q > hi - LIMIT_MARGIN))
    deg = 180.0 / math.pi
    wp_angle, wp_dist = torch.stack(wp_angle) * deg, torch.stack(wp_dist)
    limit = torch.stack(on_limit).float().mean(dim=(0, 1))
    return [f"training commands ({num_envs} envs, {seconds:g} s)",
            f"  waypoint dtheta mean {wp_angle.mean():.1f} median {wp_angle.median():.1f} deg; "
            f"dr mean {wp_dist.mean():.3f} median {wp_dist.median():.3f} m",
            f"  goal dtheta mean {torch.stack(goal_angle).mean() * deg:.1f} deg; torso height mean "
            f"{torch.stack(height).mean():.3f} m",
            "  fraction of steps on a limit, arm joints 1-6: " + " ".join(f"{x:.3f}" for x in limit.tolist())]


def main(argv=None) -> list[str]:
    args = parse_args(argv)
    policy, cfg, iteration = load(args)
    lines = [f"iteration {iteration}"]
    lines += evaluation_runs(policy, cfg, iteration, args.every, args.max_duration)
    lines += training_commands(policy, cfg, iteration, args.train_envs, args.train_seconds)
    print("\n".join(lines))
    return lines


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
