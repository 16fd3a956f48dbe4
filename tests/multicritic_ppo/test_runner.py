"""The runner: save/load/resume round trip, atomic checkpoints, mismatch errors, exports; the rollout it stores."""

import os

import numpy as np
import onnxruntime as ort
import pytest
import torch

import envs
from envs.tasks import load_task
from multicritic_ppo import CheckpointMismatch, Runner, to_rsl_rl

SMALL = ["train.actor.hidden_dims=[32, 32]", "train.critic.hidden_dims=[32, 32]", "train.num_steps_per_env=8",
         "train.save_interval=1"]


def make_runner(tmp_path, task="anymal_d_arm_fixed", extra=(), log=True):
    cfg = load_task(task, ["env.sim.num_envs=8", *SMALL, *extra])
    env = envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env))
    return Runner(env, to_rsl_rl(cfg.train), log_dir=str(tmp_path) if log else None, meta={"task": task})


def state(runner):
    alg = runner.alg
    return {"actor": {k: v.clone() for k, v in alg.actor.state_dict().items()},
            "critic": {k: v.clone() for k, v in alg.critic.state_dict().items()},
            "optim": alg.optimizer.state_dict()["state"]}


def test_save_load_resume_round_trip(tmp_path):
    torch.manual_seed(0)
    runner = make_runner(tmp_path)
    runner.learn(2)
    assert runner.completed_iterations == 2 and runner.current_learning_iteration == 1  # rsl-rl: last index
    files = sorted(os.listdir(tmp_path))
    assert "model_0.pt" in files and "model_1.pt" in files and not any(f.endswith(".tmp") for f in files)
    saved = state(runner)
    other = make_runner(tmp_path / "other")
    other.load(str(tmp_path / "model_1.pt"))
    assert other.completed_iterations == 2
    loaded = state(other)
    for part in ("actor", "critic"):
        for k, v in saved[part].items():
            torch.testing.assert_close(loaded[part][k], v)
    norm = [k for k in saved["actor"] if "obs_normalizer" in k]
    assert norm and saved["actor"]["obs_normalizer.count"] > 0  # normaliser statistics travel too
    for k, s in saved["optim"].items():
        torch.testing.assert_close(loaded["optim"][k]["exp_avg"], s["exp_avg"])
    assert other.alg.learning_rate == runner.alg.learning_rate
    seen = []
    other.env.set_learning_iteration = seen.append  # the curricula hear the iteration before each one
    other.learn(2)  # resume continues the count: the next checkpoints are model_2.pt and model_3.pt
    assert other.completed_iterations == 4 and os.path.exists(tmp_path / "other" / "model_3.pt")
    assert seen == [2, 3, 4]
    assert torch.load(tmp_path / "other" / "model_3.pt", weights_only=True)["iterations"] == 4


def test_checkpoint_of_the_rsl_rl_5_runner_loads_with_its_iteration_count(tmp_path):
    """The rsl-rl 5 runner stored the number of completed iterations in 'iter' and no 'iterations'."""
    runner = make_runner(tmp_path, log=False)
    runner.save(str(tmp_path / "new.pt"))
    legacy = torch.load(tmp_path / "new.pt", weights_only=True)
    del legacy["iterations"]
    legacy["iter"] = 651
    torch.save(legacy, tmp_path / "legacy.pt")
    other = make_runner(tmp_path, log=False)
    other.load(str(tmp_path / "legacy.pt"))
    assert other.completed_iterations == 651 and other.current_learning_iteration == 650
    fresh = make_runner(tmp_path, log=False)
    fresh.load(str(tmp_path / "new.pt"))
    assert fresh.completed_iterations == 0 and fresh.current_learning_iteration is None


def test_checkpoint_of_another_task_or_network_says_what_differs(tmp_path):
    runner = make_runner(tmp_path)
    runner.save(str(tmp_path / "a.pt"))
    stand = make_runner(tmp_path, task="anymal_d_arm_stand", log=False)
    with pytest.raises(CheckpointMismatch, match=r"reward_groups: checkpoint \['mani'\], this run \['loco', 'mani', 'cs'\]"):
        stand.load(str(tmp_path / "a.pt"))
    stand.save(str(tmp_path / "stand.pt"))
    full = make_runner(tmp_path, task="anymal_d_arm", log=False)
    with pytest.raises(CheckpointMismatch, match="task: checkpoint 'anymal_d_arm_stand', this run 'anymal_d_arm'"):
        full.load(str(tmp_path / "stand.pt"))
    full.load(str(tmp_path / "stand.pt"), allow_other_task=True)  # same networks and groups: allowed on request
    wider = make_runner(tmp_path, extra=["train.actor.hidden_dims=[64, 32]"], log=False)
    with pytest.raises(CheckpointMismatch, match=r"networks.actor.hidden_dims: checkpoint \[32, 32\], this run \[64, 32\]"):
        wider.load(str(tmp_path / "a.pt"))
    single = make_runner(tmp_path, extra=["train.algorithm.multi_critic=false"], log=False)
    with pytest.raises(CheckpointMismatch, match="algorithm"):
        single.load(str(tmp_path / "a.pt"))
    torch.save({"actor_state_dict": {}}, tmp_path / "foreign.pt")
    with pytest.raises(CheckpointMismatch, match="no metadata"):
        runner.load(str(tmp_path / "foreign.pt"))


def test_exports_match_torch_for_batch_1_and_64(tmp_path):
    runner = make_runner(tmp_path, log=False)
    paths = runner.export(str(tmp_path / "exports"))
    policy = runner.alg.get_policy().eval()
    session = ort.InferenceSession(paths["onnx"], providers=["CPUExecutionProvider"])
    jit = torch.jit.load(paths["jit"])
    for batch in (1, 64):
        obs = runner.env.get_observations()
        x = torch.randn(batch, 187)
        td = obs[:1].expand(batch).clone()
        td["policy"], td["privileged"] = x[:, :155], x[:, 155:]
        with torch.no_grad():
            expected = policy(td).numpy()
        onnx_out = session.run(["actions"], {"obs": x.numpy()})[0]
        jit_out = jit(x).detach().numpy()
        assert onnx_out.shape == (batch, 18)
        np.testing.assert_allclose(onnx_out, expected, atol=1e-5)
        np.testing.assert_allclose(jit_out, expected, atol=1e-5)


def test_export_check_is_relative_to_the_outputs_and_still_rejects_other_weights(tmp_path):
    """Outputs of ~1e4 (last layer x 1e4): float32 sums in another order differ by ~1e-3 there, which an
    absolute 1e-5 rejected; the check scales by max(1, max |output|). An ONNX file of other weights (one bias
    moved by 1e-3 of the outputs' scale) is still rejected."""
    from multicritic_ppo.export import check_onnx, export_onnx

    runner = make_runner(tmp_path, log=False)
    policy = runner.alg.get_policy()
    with torch.no_grad():
        policy.mlp[-1].weight.mul_(1e4)
        policy.mlp[-1].bias.mul_(1e4)
    path = export_onnx(policy, str(tmp_path / "large.onnx"))
    module = policy.as_onnx().eval()
    x = torch.randn(64, module.input_size)
    with torch.no_grad():
        scale = module(x).abs().max().item()
        assert scale > 1e3  # the outputs are large, so the absolute check would have been ulp-sized
        policy.mlp[-1].bias[0] += 1e-3 * scale
    with pytest.raises(RuntimeError, match="ONNX export differs from torch"):
        check_onnx(policy.as_onnx().eval(), path)


def test_weighted_behaviour_loss_by_hand():
    """L = mean(w_i l(a_i, a*_i)) / mean(w): actions (1, 0) and (0, 2) against 0 with w = (3, 1): squared errors
    (1, 0; 0, 4), weighted (3, 0; 0, 4), mean 7/4, / mean(w) 2 = 0.875 (unweighted: 5/4)."""
    from multicritic_ppo.runner import weighted_loss

    a, target = torch.tensor([[1.0, 0.0], [0.0, 2.0]]), torch.zeros(2, 2)
    mse = torch.nn.functional.mse_loss
    assert weighted_loss(mse, torch.tensor([3.0, 1.0]))(a, target).item() == pytest.approx(0.875)
    assert weighted_loss(mse, torch.tensor([5.0, 5.0]))(a, target).item() == pytest.approx(mse(a, target).item())


def test_distillation_loss_weights_reach_the_algorithm(tmp_path):
    """train.distillation.loss_weights: one per action, positive; the student's loss is the weighted one."""
    from multicritic_ppo import to_rsl_rl_distillation

    weights = [4.0] * 6 + [1.0] * 12
    cfg = load_task("anymal_d_arm_fixed", ["env.sim.num_envs=4", "env.observations.noise=true",
                                           "env.observations.clean_copy=true", *SMALL,
                                           f"train.distillation.loss_weights={weights}"])
    env = envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env))
    runner = Runner(env, to_rsl_rl_distillation(cfg.train), log_dir=None, meta={"task": "anymal_d_arm_fixed"})
    a, target = torch.zeros(2, 18), torch.zeros(2, 18)
    a[:, 0] = 1.0  # an arm action off by 1: 4 / 18 / mean(w) (2) = 1/9
    assert runner.alg.loss_fn(a, target).item() == pytest.approx(1.0 / 9.0)
    with pytest.raises(ValueError, match="loss_weights has 2 values, the env has 18 actions"):
        cfg2 = load_task("anymal_d_arm_fixed", ["env.sim.num_envs=4", "env.observations.clean_copy=true", *SMALL,
                                                "train.distillation.loss_weights=[1.0, 2.0]"])
        Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg2.env)), to_rsl_rl_distillation(cfg2.train), log_dir=None)
    with pytest.raises(ValueError, match="loss_weights must be > 0"):
        load_task("anymal_d_arm_fixed", ["train.distillation.loss_weights=[1.0, 0.0]"])


def test_resume_uses_this_runs_learning_rate(tmp_path):
    """A resumed optimizer keeps its moments but steps at the resuming config's learning rate (torch's
    load_state_dict restores the saved one, which a fixed schedule would keep while logging the new one)."""
    runner = make_runner(tmp_path, extra=["train.algorithm.schedule=fixed", "train.algorithm.learning_rate=1e-3"])
    runner.learn(1)
    other = make_runner(tmp_path / "other", extra=["train.algorithm.schedule=fixed",
                                                    "train.algorithm.learning_rate=2e-4"], log=False)
    other.load(str(tmp_path / "model_0.pt"))
    assert [g["lr"] for g in other.alg.optimizer.param_groups] == [2e-4] and other.alg.learning_rate == 2e-4
    assert other.alg.optimizer.state_dict()["state"]  # the moments came with it
    # an adaptive schedule goes on from the saved, adapted rate (rsl-rl's PPO)
    adaptive = make_runner(tmp_path / "adaptive", extra=["train.algorithm.learning_rate=2e-4"], log=False)
    adaptive.load(str(tmp_path / "model_0.pt"))
    assert adaptive.alg.learning_rate == runner.alg.learning_rate


def test_one_initial_std_per_action(tmp_path):
    """train.algorithm.init_noise_std as a list sets each action's initial std; a wrong length says so."""
    stds = [0.1 * (i + 1) for i in range(18)]  # anymal_d_arm_fixed: 6 arm + 12 leg actions
    runner = make_runner(tmp_path, extra=[f"train.algorithm.init_noise_std={stds}"], log=False)
    torch.testing.assert_close(runner.alg.actor.distribution.std_param.detach(), torch.tensor(stds))
    scalar = make_runner(tmp_path, extra=["train.algorithm.init_noise_std=0.3"], log=False)
    torch.testing.assert_close(scalar.alg.actor.distribution.std_param.detach(), torch.full((18,), 0.3))
    with pytest.raises(ValueError, match="init_noise_std has 3 values, the env has 18 actions"):
        make_runner(tmp_path, extra=["train.algorithm.init_noise_std=[0.1, 0.2, 0.3]"], log=False)
    with pytest.raises(ValueError, match="must be > 0"):
        load_task("anymal_d_arm_fixed", ["train.algorithm.init_noise_std=[0.1, -0.2]"])


def test_group_weights_from_the_config_reach_the_algorithm_in_group_order(tmp_path):
    """train.algorithm.group_weights by name -> the (G,) weights in the env's group order (loco, mani, cs);
    the single-critic ablation and negative weights are refused."""
    runner = make_runner(tmp_path, "anymal_d_arm_stand", ["train.algorithm.group_weights={cs: 0.2, loco: 0.5}"],
                         log=False)
    assert runner.alg.group_names == ["loco", "mani", "cs"]
    torch.testing.assert_close(runner.alg.group_weights, torch.tensor([0.5, 1.0, 0.2]))
    with pytest.raises(ValueError, match="needs multi_critic"):
        load_task("anymal_d_arm_fixed", ["train.algorithm.multi_critic=false",
                                         "train.algorithm.group_weights={cs: 0.2}"])
    with pytest.raises(ValueError, match="must be >= 0"):
        load_task("anymal_d_arm_fixed", ["train.algorithm.group_weights={cs: -1.0}"])


def test_clip_critics_separately_reaches_the_algorithm_and_needs_multi_critic(tmp_path):
    runner = make_runner(tmp_path, "anymal_d_arm_stand", ["train.algorithm.clip_critics_separately=true"], log=False)
    assert runner.alg.clip_critics_separately
    with pytest.raises(ValueError, match="clip_critics_separately clips each critic: it needs multi_critic"):
        load_task("anymal_d_arm_fixed", ["train.algorithm.multi_critic=false",
                                         "train.algorithm.clip_critics_separately=true"])


def test_smoothness_joints_by_name_reach_the_algorithm_as_action_indices(tmp_path):
    """"arm" -> the first six actions (actuator order: the arm, then the legs); a knee regex -> the four KFE
    actions (LF, LH, RF, RH: 8, 11, 14, 17); the single-critic ablation and a negative lambda are refused."""
    runner = make_runner(tmp_path, "anymal_d_arm_stand", ["train.algorithm.smoothness_coef=2.5",
                                                         "train.algorithm.smoothness_joints=arm"], log=False)
    assert runner.alg.smoothness_coef == 2.5 and runner.alg.smoothness_actions == [0, 1, 2, 3, 4, 5]
    runner = make_runner(tmp_path, "anymal_d_arm_stand", ["train.algorithm.smoothness_coef=1.0",
                                                         "train.algorithm.smoothness_joints=['.*_KFE']"], log=False)
    assert runner.alg.smoothness_actions == [8, 11, 14, 17]
    with pytest.raises(ValueError, match="needs multi_critic"):
        load_task("anymal_d_arm_fixed", ["train.algorithm.multi_critic=false", "train.algorithm.smoothness_coef=1.0"])
    with pytest.raises(ValueError, match="smoothness_coef must be >= 0"):
        load_task("anymal_d_arm_fixed", ["train.algorithm.smoothness_coef=-1.0"])


def test_the_rollout_pairs_each_observation_with_the_distribution_that_acted_on_it(tmp_path):
    """The PPO update's ratio and KL compare the stored distribution with the actor re-evaluated on the stored
    observation: both must be those of the step the action was taken at. An env that refilled its observation
    tensors in place would store s_t+1 beside a_t (rsl-rl keeps a reference until the step is recorded)."""
    torch.manual_seed(0)
    runner = make_runner(tmp_path, task="anymal_d_arm_stand_cpu", extra=["train.num_steps_per_env=30"], log=False)
    alg, env = runner.alg, runner.env
    obs = env.get_observations()
    seen, resets = [], 0
    with torch.inference_mode():
        for _ in range(alg.storage.num_transitions_per_env):
            seen.append(obs.clone())
            actions = alg.act(obs)
            obs, rewards, dones, extras = env.step(actions)
            resets += int(dones.sum())
            alg.process_env_step(obs, rewards, dones, extras)
    assert resets > 0  # untrained robots fall within 30 steps: the check spans resets too
    st = alg.storage
    for t, acted_on in enumerate(seen):
        for key in acted_on.keys():
            torch.testing.assert_close(st.observations[t][key], acted_on[key], rtol=0.0, atol=0.0)
    with torch.no_grad():
        alg.actor(st.observations.flatten(0, 1), stochastic_output=True)
        kl = alg.actor.get_kl_divergence(tuple(p.flatten(0, 1) for p in st.distribution_params),
                                         alg.actor.output_distribution_params)
    assert float(kl.abs().max()) == 0.0


def test_a_checkpoint_carries_the_terrain_levels_to_a_resumed_run(tmp_path, capsys):
    rough = ["env.terrain.type=rough", "env.terrain.curriculum=true", "env.terrain.num_levels=5"]
    runner = make_runner(tmp_path, extra=rough)
    levels = torch.tensor([4, 3, 2, 1, 0, 4, 3, 2])
    runner.env.env.curriculum.level[:] = levels
    runner.save(str(tmp_path / "model_0.pt"))
    resumed = make_runner(tmp_path / "resumed", extra=rough)
    resumed.load(str(tmp_path / "model_0.pt"))
    assert resumed.env.env.curriculum.level.tolist() == levels.tolist()
    assert "model_0.pt: terrain levels restored (mean 2.38" in capsys.readouterr().out  # 19 / 8 = 2.375
    flat = make_runner(tmp_path / "flat")  # no terrain curriculum: nothing to restore, nothing said
    flat.load(str(tmp_path / "model_0.pt"))
    assert "terrain" not in capsys.readouterr().out
