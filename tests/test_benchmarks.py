"""benchmarks/train_throughput.py --compare: the previous shipped recipes' settings against the new ones."""

import os
import sys

from cfg.loader import to_dict
from envs.tasks import load_task
from multicritic_ppo.runs import read_run_config

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
import train_throughput  # noqa: E402


def _settings(sim: dict, train: dict) -> tuple:
    return ({k: sim.get(k) for k in ("timestep", "decimation", "solver", "iterations", "tolerance")},
            list(train["actor"]["hidden_dims"]), list(train["critic"]["hidden_dims"]),
            train["algorithm"]["num_learning_epochs"], train["algorithm"]["num_mini_batches"])


def _learning(cfg: dict) -> tuple:
    """What the stand recipe's versions 7 and 9 learn with besides the physics and the update: the torso-height
    termination's ramp, the initial action noise, the group weights and the fine orientation kernel's weight."""
    a = cfg["train"]["algorithm"]
    return (list(cfg["env"]["curriculum"]["min_base_height_iterations"]), a["init_noise_std"],
            a.get("group_weights", {}), cfg["env"]["rewards"]["mani"]["terms"]["ee_orient_exp"]["weight"])


def test_previous_settings_are_the_previous_shipped_recipes_and_the_stand_tasks_new_ones_its_recipe():
    """--compare's stand "previous" is version 7 of the stand recipe (its config kept beside the shipped v9),
    its "new" the task's own defaults, which the shipped v9 trained with; anymal_d_arm's previous is the paper's."""
    v7 = read_run_config(os.path.join(ROOT, "checkpoints", "anymal_d_arm_stand_cpu_v7"))
    previous = to_dict(load_task("anymal_d_arm_stand_cpu", train_throughput.PREVIOUS["anymal_d_arm_stand_cpu"]))
    assert _settings(previous["env"]["sim"], previous["train"]) == _settings(v7["env"]["sim"], v7["train"])
    assert _learning(previous) == _learning(v7) == ([500, 850], 0.5, {}, 4.0)
    shipped = read_run_config(os.path.join(ROOT, "checkpoints", "anymal_d_arm_stand_cpu"))
    stand = to_dict(load_task("anymal_d_arm_stand_cpu", train_throughput.NEW["anymal_d_arm_stand_cpu"]))
    assert _settings(stand["env"]["sim"], stand["train"]) == _settings(shipped["env"]["sim"], shipped["train"]) == (
        {"timestep": 0.005, "decimation": 4, "solver": "pgs", "iterations": 10, "tolerance": None}, [256, 128],
        [64, 64], 6, 4)
    assert _learning(stand) == _learning(shipped) == ([200, 500], [0.5] * 6 + [0.3] * 12, {"loco": 0.5, "cs": 0.25},
                                                      8.0)
    assert stand["train"]["max_iterations"] == shipped["train"]["max_iterations"] == 751  # model_750: 751 iterations
    task = to_dict(load_task("anymal_d_arm"))  # the paper's settings are anymal_d_arm's defaults
    old = to_dict(load_task("anymal_d_arm", train_throughput.PREVIOUS["anymal_d_arm"]))
    assert _settings(old["env"]["sim"], old["train"]) == _settings(task["env"]["sim"], task["train"])
    assert _settings(task["env"]["sim"], task["train"])[0] == {"timestep": None, "decimation": 8, "solver": None,
                                                               "iterations": None, "tolerance": None}
    new = to_dict(load_task("anymal_d_arm", train_throughput.CPU_SETTINGS))
    assert _settings(new["env"]["sim"], new["train"]) == (
        {"timestep": 0.005, "decimation": 4, "solver": "pgs", "iterations": 10, "tolerance": None}, [256, 128],
        [128, 128], 5, 4)
    # the Newton variant of the same rate, and the paper's physics restored over a run saved with it
    newton = to_dict(load_task("anymal_d_arm_stand_cpu", train_throughput.CPU_PHYSICS_NEWTON))["env"]["sim"]
    back = to_dict(load_task("anymal_d_arm_stand_cpu", [*train_throughput.CPU_PHYSICS_NEWTON,
                                                        *train_throughput.PAPER_PHYSICS]))["env"]["sim"]
    assert _settings(newton, new["train"])[0] == {"timestep": 0.005, "decimation": 4, "solver": "newton",
                                                  "iterations": None, "tolerance": 1e-5}
    assert _settings(back, new["train"])[0] == _settings(task["env"]["sim"], task["train"])[0]


def test_new_settings_of_the_full_task_are_its_cpu_recipes():
    """--compare's anymal_d_arm "new" runner trains with the physics, networks and epochs of the CPU recipe
    (cfg/anymal_d_arm_cpu.yaml) and of the shipped v7 it trained, so the speed-up it prints is that recipe's."""
    recipe = to_dict(load_task("anymal_d_arm_cpu"))
    shipped = read_run_config(os.path.join(ROOT, "checkpoints", "anymal_d_arm_cpu"))
    new = to_dict(load_task("anymal_d_arm", train_throughput.NEW["anymal_d_arm"]))
    got = _settings(new["env"]["sim"], new["train"])
    assert got == _settings(recipe["env"]["sim"], recipe["train"])
    assert got == _settings(shipped["env"]["sim"], shipped["train"])
    assert got == (
        {"timestep": 0.005, "decimation": 4, "solver": "pgs", "iterations": 10, "tolerance": None}, [256, 128],
        [256, 128], 8, 4)
    assert set(train_throughput.NEW) == set(train_throughput.PREVIOUS)
