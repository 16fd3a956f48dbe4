"""Actions: offset targets and the action latency (targets reach the drives k steps and s substeps late)."""

import pytest
import torch

from envs.tasks import load_task
from envs.env import LocoManipEnv
from envs.mdp.actions import TargetDelay


def test_target_delay_segments_by_hand():
    """k = 2 steps, s = 3 substeps, decimation 8: step t holds T(t-3) for 3 substeps, then T(t-2) for 5."""
    delay = TargetDelay(2, 3, 8, num_envs=1, num_joints=1, device="cpu")
    delay.reset(torch.tensor([0]), torch.tensor([[-1.0]]))  # the reset pose, held until targets arrive
    held = {-3: -1.0, -2: -1.0, -1: -1.0}
    for t in range(6):
        segments = delay.push(torch.tensor([[float(t)]]))
        held[t] = float(t)
        assert [(float(x), n) for x, n in segments] == [(held[t - 3], 3), (held[t - 2], 5)]
    assert TargetDelay(0, 0, 8, 1, 1, "cpu").push(torch.ones(1, 1))[0][1] == 8  # no latency: one segment
    with pytest.raises(ValueError, match="latency_substeps"):
        TargetDelay(0, 8, 8, 1, 1, "cpu")


def test_per_env_extra_latency_by_hand():
    """k = 1, s = 2, decimation 4, env 0 one extra step, env 1 none: env 0 holds T(t-3) for 2 substeps then
    T(t-2); env 1 T(t-2) then T(t-1); a reset gives env 1 two extra steps from then on."""
    delay = TargetDelay(1, 2, 4, num_envs=2, num_joints=1, device="cpu", max_extra=2)
    delay.set_extra(torch.tensor([0, 1]), torch.tensor([1, 0]))
    delay.reset(torch.tensor([0, 1]), torch.tensor([[-1.0], [-1.0]]))
    held = {t: -1.0 for t in range(-5, 0)}
    for t in range(5):
        held[t] = float(t)
        (late, n_late), (on_time, n_on) = delay.push(torch.tensor([[float(t)], [float(t)]]))
        assert (n_late, n_on) == (2, 2)
        assert late[:, 0].tolist() == [held[t - 3], held[t - 2]] and on_time[:, 0].tolist() == [held[t - 2], held[t - 1]]
    delay.set_extra(torch.tensor([1]), torch.tensor([2]))
    delay.reset(torch.tensor([1]), torch.tensor([[7.0]]))
    (late, _), (on_time, _) = delay.push(torch.tensor([[5.0], [5.0]]))
    assert late[:, 0].tolist() == [2.0, 7.0] and on_time[:, 0].tolist() == [3.0, 7.0]  # env 1: reset pose held
    with pytest.raises(ValueError, match=r"extra latency steps must be in \[0, 2\]"):
        delay.set_extra(torch.tensor([0]), torch.tensor([3]))


def test_randomized_latency_is_drawn_per_env_at_reset():
    cfg = load_task("anymal_d_arm_stand", ["env.sim.num_envs=64", "env.randomization.latency_steps=[1, 2]"]).env
    env = LocoManipEnv(cfg)
    env.reset()
    extra = env.target_delay.extra
    assert set(extra.tolist()) == {1, 2} and env.target_delay.queue.shape[0] == 0 + 2 + 2
    off = LocoManipEnv(load_task("anymal_d_arm_stand", ["env.sim.num_envs=2", "env.randomization.latency_steps=[1, 2]",
                                                        "env.randomization.enabled=false"]).env)
    assert not off.target_delay.delayed  # the evaluation (randomization off) has no random latency
    with pytest.raises(Exception, match="0 <= low <= high"):
        load_task("anymal_d_arm_stand", ["env.randomization.latency_steps=[2, 1]"])


DECIMATION = load_task("anymal_d_arm_stand").env.sim.decimation  # 8 (400 Hz x 8)


def _applied_targets(latency_steps: int, latency_substeps: int, steps: int = 6):
    """The (targets, substeps) every physics call of an env received, and the targets the action pipeline
    computed per control step, for one fixed random action sequence."""
    overrides = ["env.sim.num_envs=2", f"env.actions.latency_steps={latency_steps}",
                 f"env.actions.latency_substeps={latency_substeps}"]
    env = LocoManipEnv(load_task("anymal_d_arm_stand", overrides).env)
    env.reset()
    reset_pos = env.robot.joint_pos.clone()
    calls, computed = [], []
    step = env.backend.step
    env.backend.step = lambda targets, n: (calls.append((targets.clone(), n)), step(targets, n))[1]
    gen = torch.Generator().manual_seed(3)
    for _ in range(steps):
        actions = 0.3 * torch.randn(2, 18, generator=gen)
        computed.append(env.action.targets(actions, env.robot.joint_pos))
        env.step(actions)
    return reset_pos, calls, computed


@pytest.mark.parametrize("k", [1, 3])
def test_latency_of_k_steps_delays_the_applied_targets_by_exactly_k_steps(k):
    reset_pos, calls, computed = _applied_targets(k, 0)
    assert [n for _, n in calls] == [DECIMATION] * 6  # one physics call per control step
    for t, (targets, _) in enumerate(calls):
        torch.testing.assert_close(targets, computed[t - k] if t >= k else reset_pos)


def test_sub_step_latency_splits_the_control_step():
    reset_pos, calls, computed = _applied_targets(0, 3)
    assert [n for _, n in calls] == [3, DECIMATION - 3] * 6  # 3 substeps of the old targets, then the new
    for t in range(6):
        torch.testing.assert_close(calls[2 * t][0], computed[t - 1] if t >= 1 else reset_pos)
        torch.testing.assert_close(calls[2 * t + 1][0], computed[t])
