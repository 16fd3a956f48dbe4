"""Configuration: YAML task files (this folder), the typed loader and the task registry (SPEC 6)."""

from .loader import (ConfigError, apply_overrides, config_diff, deep_merge, dump_yaml, from_dict, load_yaml,
                     to_dict)
from .registry import CFG_DIR, TaskRegistry, TaskSpec

TASKS = TaskRegistry()
"""The registered tasks."""
TASKS.register(TaskSpec("anymal_d_arm", "anymal_d_arm.yaml", "AnymalDArm-v0",
                        "the paper's teacher task: walk and track EE twists on rough terrain"))
TASKS.register(TaskSpec("anymal_d_arm_stand", "anymal_d_arm_stand.yaml", "AnymalDArmStand-v0",
                        "stand on flat ground (zero base command, stand gait) and track EE twists"))
TASKS.register(TaskSpec("anymal_d_arm_stand_cpu", "anymal_d_arm_stand_cpu.yaml", "AnymalDArmStandCpu-v0",
                        "the CPU training recipe of the standing task (arm gravity compensation, nearer goals)"))
TASKS.register(TaskSpec("anymal_d_arm_fixed", "anymal_d_arm_fixed.yaml", "AnymalDArmFixed-v0",
                        "torso fixed in the air, arm only: a fast sanity task"))


def load_task(name: str, overrides=()):
    """The frozen typed config (cfg.schema.TaskCfg) of a registered task with dotted overrides."""
    from .schema import TaskCfg  # imported here: the schema imports the packages that use this one

    return TASKS.load(name, TaskCfg, overrides)

__all__ = ["CFG_DIR", "TASKS", "ConfigError", "TaskRegistry", "TaskSpec", "apply_overrides", "config_diff",
           "deep_merge", "dump_yaml", "from_dict", "load_task", "load_yaml", "to_dict"]
