"""Multi-critic PPO: per-group GAE, time-out bootstrap, summed normalised advantages, losses vs stock PPO."""

import copy

import pytest
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage

from tensordict import TensorDict

from multicritic_ppo.ppo import AddToBackward, temporal_pairs, temporal_smoothness
from ppo_fixtures import ACT, GAUSS, GROUPS, G, N, T, fill, make_mc, obs_batch, synthetic  # noqa: F401

GAMMA, LAM = 0.99, 0.95


def test_gae_by_hand_two_steps():
    """One env, one group, T = 2, no dones: numbers worked out by hand."""
    alg = make_mc(num_groups=1)
    st = alg.storage
    st.group_rewards[:2, 0, 0] = torch.tensor([1.0, 2.0])
    st.values[:2, 0, 0] = torch.tensor([0.5, 1.5])
    st.dones.zero_()
    alg.storage.num_transitions_per_env = 2
    alg.critic = lambda obs: torch.full((N, 1), 3.0)  # V(s_2) = 3
    alg.compute_returns(obs_batch())
    # delta_1 = 2 + 0.99 * 3 - 1.5 = 3.47;  A_1 = 3.47;         R_1 = 4.97
    # delta_0 = 1 + 0.99 * 1.5 - 0.5 = 1.985; A_0 = 1.985 + 0.9405 * 3.47 = 5.248535; R_0 = 5.748535
    torch.testing.assert_close(st.returns[:2, 0, 0], torch.tensor([5.748535, 4.97]))


def reference_returns(rewards, values, dones, last_values):
    """Per env and group, plain Python loops over time."""
    Tn, n, g = rewards.shape
    out = torch.zeros_like(rewards)
    for j in range(n):
        for k in range(g):
            adv = 0.0
            for t in reversed(range(Tn)):
                next_v = last_values[j, k] if t == Tn - 1 else values[t + 1, j, k]
                not_done = 0.0 if dones[t, j] else 1.0
                delta = rewards[t, j, k] + GAMMA * not_done * next_v - values[t, j, k]
                adv = delta + GAMMA * LAM * not_done * adv
                out[t, j, k] = adv + values[t, j, k]
    return out


def test_per_group_gae_and_summed_normalised_advantage(synthetic):
    alg = make_mc()
    last_obs = fill(alg, synthetic)
    st = alg.storage
    with torch.no_grad():
        last_values = alg.critic(last_obs)
    expected = reference_returns(st.group_rewards, st.values, synthetic[1], last_values)
    alg.compute_returns(last_obs)
    torch.testing.assert_close(st.returns, expected)
    adv = expected - st.values
    flat = adv.flatten(0, 1)
    normalised = (adv - flat.mean(0)) / (flat.std(0) + 1e-8)
    torch.testing.assert_close(st.advantages[..., 0], normalised.sum(-1))


def test_normalised_sum_by_hand_is_blind_to_a_groups_reward_scale():
    """gamma = 0, V = 0: A_t,g = r_t,g. Group 0 is +1 on the first 15 of the 30 samples and -1 on the others
    (mean 0, unbiased std sqrt(30/29)), so its normalised advantage is +-sqrt(29/30) = +-0.983192; group 1 is
    5 + 2 r_0 -- another scale and offset, the same normalised advantage -- so A_t = +-1.966384."""
    advantages, sign = sign_rollout_advantages(make_mc(num_groups=2))
    torch.testing.assert_close(advantages, 1.966384 * sign, rtol=0, atol=1e-5)


def sign_rollout_advantages(alg, slope: float = 2.0):
    """The surrogate's advantages (T, N) of the two-group rollout above (gamma = 0, V = 0; group 1 = 5 + slope r_0),
    and its signs."""
    st = alg.storage
    sign = torch.where(torch.arange(T * N) < 15, 1.0, -1.0).view(T, N)
    st.group_rewards[..., 0], st.group_rewards[..., 1] = sign, 5.0 + slope * sign
    st.values.zero_()
    st.dones.zero_()
    alg.gamma = 0.0
    alg.critic = lambda obs: torch.zeros(N, 2)
    alg.compute_returns(obs_batch())
    return st.advantages[..., 0], sign


def test_group_weights_scale_each_normalised_advantage_by_name():
    """The rollout above with group 1 = 5 - 2 r_0 (normalised: -A~_0) and group_weights {g1: 0.25}: A_t = 1 A~_0 +
    0.25 (-A~_0) = 0.75 (+-0.983192) = +-0.737394 (the weight on group 0 instead would give -0.737394); an unknown
    group name is refused with the closest one."""
    advantages, sign = sign_rollout_advantages(make_mc(num_groups=2, group_weights={"g1": 0.25}), slope=-2.0)
    torch.testing.assert_close(advantages, 0.737394 * sign, rtol=0, atol=1e-5)
    with pytest.raises(ValueError, match=r"unknown reward group\(s\) 'g_1' \(did you mean 'g1'\?\)"):
        make_mc(num_groups=2, group_weights={"g_1": 0.5})


def test_time_out_bootstrap_only_for_timed_out_envs(synthetic):
    rewards, dones, time_outs, obs = synthetic
    alg = make_mc()
    values = []
    for t in range(T):
        alg.act(obs[t])
        values.append(alg.transition.values.clone())
        alg.process_env_step(obs[t + 1], rewards[t].sum(1), dones[t],
                             {"reward_groups": rewards[t], "time_outs": time_outs[t].float()})
    st = alg.storage
    expected = rewards.clone()
    expected[3, 2] += GAMMA * values[3][2]  # r_3,g of env 2 += gamma V_g(s_3) for every group g
    torch.testing.assert_close(st.group_rewards, expected)
    torch.testing.assert_close(st.rewards[..., 0], expected.sum(-1))  # the stock buffer holds the total


def make_stock():
    torch.manual_seed(0)
    obs = obs_batch()
    actor = MLPModel(obs, GROUPS, "actor", ACT, [16, 16], "elu", True, distribution_cfg=GAUSS)
    critic = MLPModel(obs, GROUPS, "critic", 1, [16, 16], "elu", True)
    storage = RolloutStorage("rl", N, T, obs, [ACT])
    return PPO(actor, critic, storage, num_learning_epochs=2, num_mini_batches=2)


def test_one_group_equals_stock_ppo(synthetic):
    stock, mc = make_stock(), make_mc(num_groups=1)
    mc.actor.load_state_dict(stock.actor.state_dict())
    mc.critic.critics[0].load_state_dict(stock.critic.mlp.state_dict())
    mc.critic.obs_normalizer.load_state_dict(stock.critic.obs_normalizer.state_dict())
    mc.optimizer = torch.optim.Adam(list(mc.actor.parameters()) + list(mc.critic.parameters()), lr=stock.learning_rate)
    rewards, dones, time_outs, obs = synthetic
    losses = []
    for alg in (stock, mc):
        torch.manual_seed(42)
        for t in range(T):
            alg.act(obs[t])
            alg.process_env_step(obs[t + 1], rewards[t, :, 0], dones[t],
                                 {"reward_groups": rewards[t, :, :1], "time_outs": time_outs[t].float()})
        alg.compute_returns(obs[T])
        losses.append(alg.update()[0])
    for key in ("value", "surrogate", "entropy"):
        assert losses[1][key] == pytest.approx(losses[0][key], rel=1e-6, abs=1e-7), key
    for a, b in zip(stock.actor.parameters(), mc.actor.parameters()):
        torch.testing.assert_close(a, b)
    torch.testing.assert_close(stock.critic.mlp[0].weight, mc.critic.critics[0][0].weight)


def test_value_term_is_coef_times_the_sum_of_the_critics_losses(synthetic):
    """One epoch, one mini-batch, SGD, fixed lr, no clipping of the gradient: the loss is evaluated at the
    parameters of the rollout, where V = V_old, so L_g = mean_b (V_g - R_g)^2 = mean_b A_g^2, and the critic
    moves by exactly -lr * coef * grad(sum_g L_g) (the surrogate and the entropy do not reach the critic)."""
    coef, lr = 0.7, 1e-3
    alg = make_mc(value_loss_coef=coef, learning_rate=lr, optimizer="sgd", schedule="fixed", max_grad_norm=1e9)
    alg.num_learning_epochs, alg.num_mini_batches = 1, 1
    last = fill(alg, synthetic)
    alg.compute_returns(last)
    st = alg.storage
    expected_g = st.group_advantages.pow(2).mean(dim=(0, 1))  # (G,)
    critic0 = copy.deepcopy(alg.critic)
    returns, obs = st.returns.flatten(0, 1).clone(), st.observations.flatten(0, 1).clone()
    loss_v = (critic0(obs) - returns).pow(2).mean(dim=0).sum()
    grads = torch.autograd.grad(loss_v, list(critic0.parameters()))
    losses, stats = alg.update()
    for g in range(G):
        assert losses[f"value_g{g}"] == pytest.approx(expected_g[g].item(), rel=1e-5)
    assert losses["value"] == pytest.approx(expected_g.sum().item(), rel=1e-5)
    for p0, grad, p1 in zip(critic0.parameters(), grads, alg.critic.parameters()):
        torch.testing.assert_close(p1, p0 - lr * coef * grad, rtol=1e-5, atol=1e-7)
    # the group statistics of the rollout: mean step reward of group 1 over (T, N) as filled
    rewards = synthetic[0].clone()
    rewards[3, 2] += GAMMA * st.values[3, 2]  # the time-out bootstrap
    assert stats["Groups/g1/step_reward"] == pytest.approx(rewards[..., 1].mean().item(), rel=1e-5)
    assert stats["Optimizer/learning_rate"] == lr  # rsl-rl's own stats come through


def test_update_kl_is_the_closed_form_gaussian_kl_from_the_collecting_policy(synthetic):
    """Policy/update_kl = mean over the rollout of sum_i [log(s1_i/s0_i) + (s0_i^2 + (m0_i - m1_i)^2) / (2 s1_i^2)
    - 1/2], (m0, s0) the policy that acted (a copy taken before the update), (m1, s1) the updated one, both
    evaluated here from their deterministic outputs and std parameters. KL(new || old) differs: the std moves."""
    alg = make_mc(learning_rate=3e-2, schedule="fixed")
    before = copy.deepcopy(alg.actor)
    last = fill(alg, synthetic)
    alg.compute_returns(last)
    obs = alg.storage.observations.flatten(0, 1).clone()
    _, stats = alg.update()
    with torch.no_grad():
        m0, m1 = before(obs), alg.actor(obs)
        s0, s1 = before.distribution.std_param, alg.actor.distribution.std_param
    kl = (torch.log(s1 / s0) + (s0**2 + (m0 - m1) ** 2) / (2 * s1**2) - 0.5).sum(dim=-1).mean().item()
    reverse = (torch.log(s0 / s1) + (s1**2 + (m0 - m1) ** 2) / (2 * s0**2) - 0.5).sum(dim=-1).mean().item()
    assert kl > 1e-4 and abs(reverse - kl) > 0.01 * kl  # the update moved the policy, the direction matters
    assert stats["Policy/update_kl"] == pytest.approx(kl, rel=1e-4)


def test_per_critic_losses_average_the_mini_batches(synthetic):
    """Two epochs x two mini-batches: the recorded per-critic losses are the means over the 4 steps; each is
    checked against the loss of the same mini-batch recomputed from the critic before that step."""
    alg = make_mc()
    last = fill(alg, synthetic)
    alg.compute_returns(last)
    seen = []
    step = alg.optimizer.step

    def step_and_record(*a, **k):
        batch = alg.storage.current_batch
        with torch.no_grad():
            seen.append(alg.value_losses(alg.critic(batch.observations), batch.values, batch.returns))
        return step(*a, **k)

    alg.optimizer.step = step_and_record
    losses, _ = alg.update()
    assert len(seen) == 4
    mean = torch.stack(seen).mean(0)
    for g in range(G):
        assert losses[f"value_g{g}"] == pytest.approx(mean[g].item(), rel=1e-5)
    assert all(losses[f"value_g{g}"] > 0 for g in range(G))
    assert alg.storage.current_batch is None  # nothing recorded outside the update
    with torch.no_grad():
        alg.critic(last)  # a forward pass outside update() adds nothing
    assert alg._value_loss_sums is None


@pytest.mark.parametrize("batched", [False, True])
def test_critic_grad_norms_are_each_critics_gradient_before_the_joint_clip(synthetic, monkeypatch, batched):
    """rsl-rl clips all critics together; the logged norms are each critic's, read from the gradients that
    clip receives, and the clip factor min(1, max / (total + 1e-6)) of the total it returns (max 1e-3: every
    step clipped)."""
    alg = make_mc(batched=batched, max_grad_norm=1e-3)
    alg.compute_returns(fill(alg, synthetic))
    critic_params = {id(p) for p in alg.critic.parameters()}
    seen, totals = [], []
    clip = torch.nn.utils.clip_grad_norm_

    def clip_and_record(params, max_norm, *a, **k):
        params = list(params)
        if id(params[0]) in critic_params:
            c = alg.critic.critics
            if batched:
                grads = [[p.grad[g] for p in (*c.weights, *c.biases)] for g in range(G)]
            else:
                grads = [[p.grad for p in c[g].parameters()] for g in range(G)]
            seen.append(torch.stack([torch.sqrt(sum((x ** 2).sum() for x in gr)) for gr in grads]))
            totals.append(clip(params, max_norm, *a, **k))
            return totals[-1]
        return clip(params, max_norm, *a, **k)

    monkeypatch.setattr(torch.nn.utils, "clip_grad_norm_", clip_and_record)
    _, stats = alg.update()
    assert len(seen) == 4  # 2 epochs x 2 mini-batches
    mean = torch.stack(seen).mean(0)
    for g in range(G):
        assert stats[f"Critics/grad_norm_g{g}"] == pytest.approx(mean[g].item(), rel=1e-5)
    coef = torch.stack([(1e-3 / (t + 1e-6)).clamp(max=1.0) for t in totals]).mean()
    assert stats["Critics/clip_coef"] == pytest.approx(coef.item(), rel=1e-5)
    assert stats["Critics/clip_coef"] < 1.0


@pytest.mark.parametrize("batched", [False, True])
def test_clip_critics_separately_gives_each_critic_its_own_clip(synthetic, batched):
    """max_grad_norm 1e-3, every critic's gradient far above it: after rsl-rl's joint clip and the rescale each
    critic's gradient norm is m n_g / (n_g + 1e-6), i.e. 1e-3 each, where the joint clip alone leaves them in the
    ratio of their norms (their sum of squares at 1e-3^2)."""
    alg = make_mc(batched=batched, max_grad_norm=1e-3, clip_critics_separately=True)
    alg.compute_returns(fill(alg, synthetic))
    c = alg.critic.critics
    after = []

    def record(optimizer, args, kwargs):  # after the step: the gradients it used (the step leaves them)
        grads = [[p.grad[g] for p in (*c.weights, *c.biases)] if batched else [p.grad for p in c[g].parameters()]
                 for g in range(G)]
        after.append(torch.stack([torch.sqrt(sum((x ** 2).sum() for x in gr)) for gr in grads]))

    alg.optimizer.register_step_post_hook(record)
    _, stats = alg.update()
    assert len(after) == 4
    before = [stats[f"Critics/grad_norm_g{g}"] for g in range(G)]
    assert min(before) > 1e-2  # every step clipped
    torch.testing.assert_close(torch.stack(after), torch.full((4, G), 1e-3), rtol=1e-4, atol=0.0)


def test_critic_grad_norms_are_read_again_after_the_all_reduce(monkeypatch):
    """Under torchrun rsl-rl averages the gradients between backward and the clip: a stand-in for the all-reduce
    that halves every gradient halves the norms the step records (critic g's loss: (g + 1) times its values)."""
    from rsl_rl.algorithms import PPO

    from multicritic_ppo.ppo import CriticGradNorms

    alg = make_mc()

    def halve(self):
        for p in self.critic.parameters():
            p.grad.mul_(0.5)

    monkeypatch.setattr(PPO, "reduce_parameters", halve)
    with CriticGradNorms(alg.critic, alg.optimizer, None) as grads:
        alg._critic_grads = grads
        alg.optimizer.zero_grad()
        (alg.critic(obs_batch()) * torch.arange(1.0, G + 1)).sum().backward()
        local = torch.stack([torch.sqrt(sum((p.grad ** 2).sum() for p in c.parameters())) for c in alg.critic.critics])
        alg.reduce_parameters()
        alg.optimizer.step()
    torch.testing.assert_close(grads.norms[0], 0.5 * local, rtol=1e-5, atol=0.0)
    assert grads.stats(["a", "b", "c"])["Critics/grad_norm_c"] == pytest.approx(0.5 * float(local[2]), rel=1e-5)


def test_batched_critics_are_the_same_function():
    plain, batched = make_mc(), make_mc(batched=True)
    c_plain, c_batched = plain.critic, batched.critic
    with torch.no_grad():
        for g, critic in enumerate(c_plain.critics):
            linears = [m for m in critic if isinstance(m, torch.nn.Linear)]
            for layer, lin in enumerate(linears):
                c_batched.critics.weights[layer][g].copy_(lin.weight.T)
                c_batched.critics.biases[layer][g, 0].copy_(lin.bias)
    obs = obs_batch(seed=5)
    torch.testing.assert_close(c_batched(obs), c_plain(obs))
    # separate parameters: a gradient of critic 1's output reaches only critic 1's slice
    c_batched(obs)[:, 1].sum().backward()
    grad = c_batched.critics.weights[0].grad
    assert grad[0].abs().sum() == 0 and grad[2].abs().sum() == 0 and grad[1].abs().sum() > 0


def test_critics_have_their_own_parameters():
    alg = make_mc()
    ids = {id(p) for c in alg.critic.critics for p in c.parameters()}
    assert len(ids) == G * 6  # 3 linear layers x (weight, bias) per critic
    c = alg.critic
    assert not torch.equal(c.critics[0][0].weight, c.critics[1][0].weight)


def test_temporal_pairs_by_hand():
    """T = 4, N = 2; env 0's episode ends at step 1, env 1's at step 3 (the last step pairs with nothing anyway):
    pairs t N + n = 0, 1 (t = 0), 3 (t = 1, env 1 only), 4, 5 (t = 2)."""
    dones = torch.zeros(4, 2, 1, dtype=torch.uint8)
    dones[1, 0, 0] = dones[3, 1, 0] = 1
    assert temporal_pairs(dones).tolist() == [0, 1, 3, 4, 5]


def test_temporal_smoothness_by_hand():
    """mu(o) = 2 o, N = 2, pairs 0 and 1 (successors 2 and 3): o_0 = (0, 0) -> o_2 = (1, 0): |(2, 0)|^2 = 4;
    o_1 = (1, 1) -> o_3 = (1, 3): |(0, 4)|^2 = 16; mean 10. Action 1 alone: (0 + 16) / 2 = 8."""
    obs = TensorDict({"policy": torch.tensor([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [1.0, 3.0]])}, batch_size=[4])
    actor = lambda o: 2.0 * o["policy"]  # noqa: E731
    pairs = torch.tensor([0, 1])
    assert temporal_smoothness(actor, obs, pairs, num_envs=2).item() == pytest.approx(10.0)
    assert temporal_smoothness(actor, obs, pairs, num_envs=2, actions=[1]).item() == pytest.approx(8.0)


def test_add_to_backward_adds_the_extra_loss_once():
    """y = x (forward), L = sum(3 y + y^2) with y used twice, extra = a^2: dL/dx = 3 + 2 x = (5, 7) at x = (1, 2),
    d/da = 2 a = 6 at a = 3 -- once, not once per use of y."""
    x = torch.tensor([1.0, 2.0], requires_grad=True)
    a = torch.tensor(3.0, requires_grad=True)
    y = AddToBackward.apply(x, a ** 2)
    torch.testing.assert_close(y, x.detach())
    (3.0 * y + y ** 2).sum().backward()
    torch.testing.assert_close(x.grad, torch.tensor([5.0, 7.0]))
    assert a.grad.item() == pytest.approx(6.0)


def grads_of_one_update(synthetic, **alg_kwargs):
    """The actor's and the critics' gradients at the optimizer step of an update of one epoch and one mini-batch
    (no clip), the losses it reports, the algorithm and its rollout's observations."""
    alg = make_mc(num_learning_epochs=1, num_mini_batches=1, max_grad_norm=1e9, **alg_kwargs)
    alg.compute_returns(fill(alg, synthetic))
    obs = alg.storage.observations.flatten(0, 1).clone()
    grads = []
    alg.optimizer.register_step_pre_hook(lambda opt, args, kwargs: grads.append(
        ([p.grad.clone() for p in alg.actor.parameters()], [p.grad.clone() for p in alg.critic.parameters()])))
    losses, _ = alg.update()
    return *grads[0], losses, alg, obs


def test_smoothness_adds_lambda_times_its_gradient_to_the_actor(synthetic):
    """One mini-batch holds every pair: with lambda = 0.7 the actor's gradient is the plain update's plus 0.7 dL_s,
    L_s over the synthetic rollout's 21 pairs (T = 5, N = 6: 4 x 6 candidates, less the 3 steps that end an
    episode), computed by the pure function apart; the update reports L_s. The critics' gradients are the plain
    update's: L_s depends on the actor alone."""
    plain, plain_critic, _, _, _ = grads_of_one_update(synthetic)
    smooth, smooth_critic, losses, alg, obs = grads_of_one_update(synthetic, smoothness_coef=0.7,
                                                                  smoothness_actions=[0, 2])
    for c0, c1 in zip(plain_critic, smooth_critic, strict=True):
        torch.testing.assert_close(c1, c0)
    pairs = temporal_pairs(alg.storage.dones)
    assert len(pairs) == 21
    fresh = make_mc()  # the actor before the update (same seed), to differentiate L_s apart
    ls = temporal_smoothness(fresh.actor, obs, pairs, N, actions=[0, 2])
    expected = torch.autograd.grad(ls, list(fresh.actor.parameters()), allow_unused=True)
    assert losses["smoothness"] == pytest.approx(ls.item(), rel=1e-5)
    assert ls.item() > 0
    for p0, p1, d in zip(plain, smooth, expected):
        torch.testing.assert_close(p1 - p0, 0.7 * (torch.zeros_like(p0) if d is None else d), rtol=1e-4, atol=1e-6)


def test_smoothness_draws_each_pair_once_per_update_in_expectation(synthetic, monkeypatch):
    """2 epochs x 2 mini-batches, 21 pairs: every mini-batch step draws ceil(21 / 4) = 6 distinct pairs."""
    import multicritic_ppo.ppo as ppo_module
    drawn = []
    real = ppo_module.temporal_smoothness

    def record(actor, obs, pairs, *a, **k):
        drawn.append(pairs.tolist())
        return real(actor, obs, pairs, *a, **k)

    monkeypatch.setattr(ppo_module, "temporal_smoothness", record)
    alg = make_mc(smoothness_coef=1.0)
    alg.compute_returns(fill(alg, synthetic))
    valid = set(temporal_pairs(alg.storage.dones).tolist())
    alg.update()
    assert [len(d) for d in drawn] == [6] * 4
    assert all(len(set(d)) == 6 and set(d) <= valid for d in drawn)


def test_rejects_missing_groups_and_unsupported_options(synthetic):
    alg = make_mc()
    alg.act(synthetic[3][0])
    with pytest.raises(KeyError, match="reward_groups"):
        alg.process_env_step(synthetic[3][1], torch.zeros(N), torch.zeros(N, dtype=torch.bool), {})
    with pytest.raises(ValueError, match="normalize_advantage_per_mini_batch"):
        make_mc(normalize_advantage_per_mini_batch=True)
    with pytest.raises(ValueError, match="rnd_cfg"):
        make_mc(rnd_cfg={"weight": 1.0})
    copy.deepcopy(alg.critic)  # the model is a plain module
