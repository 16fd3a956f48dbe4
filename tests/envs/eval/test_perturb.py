"""Evaluation perturbations: parsing, the env settings they become, and what they do to the simulation."""

import pytest
import torch

from envs.tasks import load_task
from deploy import fall
from envs.env import LocoManipEnv
from deploy import trajectories as tr
from envs.eval import Run, rollout, with_starts
from envs.eval.perturb import Perturbation, parse, robustness_table
from envs.eval.report import conditions_line
from deploy.suites import WALK_COMMAND


EVAL = ["env.randomization.enabled=false", "env.terrain.type=plane", *fall.env_overrides()]  # as evaluation.make_env


def make_env(spec: str, n: int = 2, task: str = "anymal_d_arm_stand_cpu", overrides=()) -> LocoManipEnv:
    env = LocoManipEnv(load_task(task, [*EVAL, f"env.sim.num_envs={n}", *overrides, *parse(spec).overrides()]).env)
    env.reset()
    return env


def test_parse_names_keys_and_rejects_bad_input():
    p = parse("every=2, push=0.5")
    assert p.name == "push=0.5,every=2" and p.get("push") == 0.5 and parse("none") == Perturbation()
    assert "env.actions.latency_steps=2" in parse("latency=2").overrides()
    # 10 ms = 4 substeps of 2.5 ms (the paper's physics) = 2 substeps of 5 ms (the CPU tasks'); 30 ms at 5 ms x 4:
    # 6 substeps = 1 control step + 2 substeps
    for ms, timestep, decimation, (steps, sub) in ((10, 0.0025, 8, (0, 4)), (10, 0.005, 4, (0, 2)),
                                                    (30, 0.005, 4, (1, 2)), (0, 0.005, 4, (0, 0))):
        assert parse(f"latency_ms={ms}").overrides(timestep, decimation) == [
            f"env.actions.latency_steps={steps}", f"env.actions.latency_substeps={sub}"]
    with pytest.raises(ValueError, match="latency_ms needs the task's timestep"):
        parse("latency_ms=10").overrides()
    with pytest.raises(ValueError, match="not both"):
        parse("latency_ms=10,latency=1").overrides(0.005, 4)
    for spec, message in (("frction=0.3", r"unknown key 'frction' \(did you mean friction\?\)"),
                          ("latency=1.5", r"must be an integer in \[0, 50\]"),
                          ("friction=0", r"must be a number in \(0.0, 3.0\]"),
                          ("latency=1000", r"latency \(action latency \[control steps\]\) must be an integer in"),
                          ("payload=1e6", r"must be a number in \[0.0, 20.0\], got '1e6'"), ("push=nan", "a number"),
                          ("every=3", "need a push"), ("push=1,push_obs=2", "must be 0 or 1"),
                          ("push=1,push=2", "given twice")):
        with pytest.raises(ValueError, match=message):
            parse(spec)


def test_nominal_randomization_simulates_the_unperturbed_evaluation():
    """A push of 0 m/s and the nominal friction switch the randomizer on at nominal values -- with the wrench
    intervals switching every 1-2 steps so that their zero forces are applied too: from the same initial
    states the simulation and the observations stay the unperturbed ones (to the float32 rounding of the
    nominal masses and friction the randomizer writes back, 6e-7 relative). The config trains with one extra
    control step of random latency, as the walk-and-reach recipes do: the perturbations switch it off."""
    fast = ["env.randomization.wrench_on_range=[0.02, 0.04]", "env.randomization.wrench_off_range=[0.02, 0.04]"]
    trained = ["env.sim.num_envs=2", "env.randomization.latency_steps=[1, 1]"]
    envs = []
    for spec, extra in (("none", []), ("push=0,every=0.1", fast), ("friction=0.8", fast)):
        cfg = load_task("anymal_d_arm_stand", [*EVAL, *trained, *parse(spec).overrides(), *extra])
        envs.append(LocoManipEnv(cfg.env))
    start = envs[0].sample_initial_states(2, torch.Generator().manual_seed(0))
    for env in envs:
        env.reset(initial_state=start)
    gen = torch.Generator().manual_seed(0)
    wrench_steps = 0  # steps with a (zero) wrench switched on
    for _ in range(20):
        actions = _hold_default(envs[0]) + 0.1 * torch.randn(2, 18, generator=gen)
        for env in envs:
            env.step(actions)
        r = envs[2].randomized
        wrench_steps += int(bool(r.torso_wrench.on.any() or r.ee_force.on.any()))
    assert not any(env.episode_length.min() < 20 for env in envs)  # no env fell and restarted
    assert envs[1].cfg.randomization.enabled and envs[1].randomized.push_age.max() < 0.1  # pushed (by 0) 4 times
    assert wrench_steps >= 5
    for env in envs[1:]:
        torch.testing.assert_close(env.backend.state.qpos, envs[0].backend.state.qpos, rtol=0, atol=1e-5)
        # every observation but the sampled commands, which the env draws after the randomizer's draws (the
        # evaluation's commands are its own: test_every_perturbation_starts_from_the_same_state_and_commands)
        state = slice(0, env.observations.slices["policy"]["base_velocity_command"].start)
        torch.testing.assert_close(env.obs["policy"][:, state], envs[0].obs["policy"][:, state], rtol=0, atol=1e-4)


def test_push_has_the_given_size_every_interval_and_the_privileged_observation_optional():
    seen = make_env("push=0.5,every=3", n=8, task="anymal_d_arm_stand")
    hidden = make_env("push=0.5,every=3,push_obs=0", n=8, task="anymal_d_arm_stand")
    for k in range(1, 151):  # 150 steps of 0.02 s: the first push at step 150 (3 s), not a step later
        for env in (seen, hidden):
            env.step(_hold_default(env))
        assert bool((seen.randomized.push_age < 0.01).all()) == (k == 150), k
    push = seen.randomized.push
    torch.testing.assert_close(push[:, :2].norm(dim=-1), torch.full((8,), 0.5))
    assert (push[:, 2:] == 0).all() and push[:, 0].std() > 0.1  # horizontal, random directions
    torch.testing.assert_close(seen.obs["privileged"][:, seen.observations.slices["privileged"]["base_push"]][:, :3].norm(dim=-1), torch.full((8,), 0.5))
    assert (hidden.obs["privileged"][:, hidden.observations.slices["privileged"]["base_push"]] == 0).all()


def _hold_default(env: LocoManipEnv) -> torch.Tensor:
    """Actions that put the joint targets at the default pose: a = (q0 - q) / scale."""
    return (env.scene.default_joint_pos - env.robot.joint_pos) / env.action.scale


def _mean_foot_load(env: LocoManipEnv, steps: int = 150, average: int = 50) -> float:
    """Vertical foot force [N] summed over the feet, averaged over the last ``average`` of ``steps`` control
    steps, holding the default pose."""
    loads = []
    for k in range(steps):
        env.step(_hold_default(env))
        if k >= steps - average:
            loads.append(env.robot.foot_force_w[..., 2].sum(-1))
    return torch.stack(loads).mean(0)


def test_payload_weight_reaches_the_foot_contact_forces_despite_arm_gravity_compensation():
    """With the arm's bodies gravity-compensated (the explicit option), 2 kg at the EE still add
    2 kg x 9.81 m/s^2 = 19.6 N to the feet: the payload is not compensated."""
    gravcomp = ["env.robot.arm_gravity_compensation=1.0"]
    base, loaded = make_env("none", overrides=gravcomp), make_env("payload=2", overrides=gravcomp)
    torch.testing.assert_close(loaded.obs["privileged"][:, loaded.observations.slices["privileged"]["ee_mass"]], torch.full((2, 1), 2.0))
    diff = _mean_foot_load(loaded) - _mean_foot_load(base)
    torch.testing.assert_close(diff, torch.full((2,), 2.0 * 9.81), rtol=0.03, atol=0.0)


def test_friction_and_noise_reach_the_model_and_the_observations():
    env = make_env("friction=0.4,noise=2", n=64, task="anymal_d_arm_stand")
    feet = env.scene.foot_geoms.numpy()
    assert (env.backend.get_model(3).geom_friction[feet, 0] == pytest.approx(0.4))
    assert (env.randomized.friction == 0.4).all()
    assert env.cfg.observations.noise and env.cfg.observations.noise_scale == 2.0
    bound = 2.0 * env.cfg.observations.noise_ranges["joint_vel"]
    clean = env.observations.compute(env)  # with noise: two draws differ by at most 2 x the bound
    again = env.observations.compute(env)
    d = (clean["policy"] - again["policy"])[:, env.observations.slices["policy"]["joint_vel"]].abs()
    assert d.max() <= 2 * bound + 1e-5 and d.max() > bound


def test_robustness_table_pairs_starts_by_hand():
    def rec(p, start, dr, falls=0):
        return {"perturbation": p, "name": "line", "start": start, "dr": dr, "dtheta": 1.0, "dr_dot": 0.1,
                "height_mean": 0.4, "height_min": 0.3, "falls": falls, "approach_falls": 0}
    recs = [rec("none", 0, 0.02), rec("none", 1, 0.04), rec("push=1", 0, None, falls=1), rec("push=1", 1, 0.05)]
    rows = robustness_table(recs).splitlines()
    assert rows[2].startswith("| none | 0.0300 ± 0.0100 |") and rows[2].endswith("| 0/2 (0) | - |")
    # only start 1 is scored in both: 0.05 - 0.04 = +0.01 (the fall counts, without errors); pairing by position
    # (0.05 - 0.02) would give +0.03, against the baseline's mean +0.02
    assert rows[3].startswith("| push=1 | 0.0500 ± 0.0000 |") and rows[3].endswith("| 1/2 (0) | +0.0100 ± 0.0000 |")


def test_conditions_line_counts_the_starts_of_a_run_under_each_perturbation_apart():
    """Two perturbations x two starts of one path: 2 starts per run (not 4: a run is a path under one perturbation
    on one ground); the perturbations are left out of the line when the table has a row for each."""
    recs = [{"name": "line", "perturbation": p, "start": s} for p in ("none", "push=1") for s in (0, 1)]
    assert conditions_line(recs, perturbation=False) == "Random starts per run: 2.\n\n"
    rough = [{**r, "terrain": "rough"} for r in recs[:2]]
    assert conditions_line(recs[:2] + rough, perturbation=False).startswith("Random starts per run: 2.\n")


def test_every_perturbation_starts_from_the_same_state_and_commands():
    """The robustness table pairs runs by start: after the rollout's reset to start k (state and gait phase
    from its own generator), every condition has the same state, gait phases and commands -- also a walking
    gait, whose phase the env would otherwise draw after the randomizer's draws."""
    specs = ("none", "push=0.3,every=3", "friction=0.4", "payload=1.5", "latency=1", "noise=1")
    walking = WALK_COMMAND
    runs = with_starts([Run("linear", "walking", 0.1, tr.linear(0), 3.0)], 6)
    after = []
    for spec in specs:
        env = LocoManipEnv(load_task("anymal_d_arm_stand_cpu", [*EVAL, "env.sim.num_envs=6", "env.commands.gait.gait=trot",
                                                              *parse(spec).overrides()]).env)
        rollout(env, lambda obs: torch.zeros(6, 18), runs, max_duration=0.02, progress=False, seed=0)
        after.append((env.commands.gait.phase.clone(), env.commands.base_velocity.command.clone(),
                      env.commands.ee.goal_pos.clone()))
    assert tuple(after[0][1][0].tolist()) == pytest.approx(walking)  # walking: the phase matters
    for spec, state in zip(specs[1:], after[1:]):  # (the initial states are the rollout's, by construction)
        for a, b in zip(state, after[0]):
            torch.testing.assert_close(a, b, rtol=0, atol=0, msg=spec)
    assert after[0][0].std() > 0.1  # the starts' phases differ among themselves
