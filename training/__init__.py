"""Training a policy: what ``train.py`` runs, as a library (``evaluation`` is ``play.py``'s).

    options   the flags checked and turned into dotted settings (``check_flags``, ``flag_overrides``), torchrun's
              per-rank seed and device (``distributed_overrides``)
    sittings  the task config at an iteration, the runner with its resume / warm start / teacher, the run folder
              and its sitting configs, the learning loop across stage boundaries (``learn_stages``)
    signals   SIGTERM / SIGINT: save and exit 75 during training, at once (128 + N) elsewhere (``SignalStop``)
"""

from .options import DISTILL_KEYS, FLAG_KEYS, check_flags, distributed_overrides, flag_overrides, flag_settings
from .signals import EXIT_STOPPED, SignalStop
from .sittings import (build_runner, check_resumed_mode, last_trained, learn_stages, load_config, prepare_run_dir,
                       start_iterations, start_runner, teacher_checkpoint)

__all__ = ["DISTILL_KEYS", "EXIT_STOPPED", "FLAG_KEYS", "SignalStop", "build_runner", "check_flags",
           "check_resumed_mode", "distributed_overrides", "flag_overrides", "flag_settings", "last_trained",
           "learn_stages", "load_config", "prepare_run_dir", "start_iterations", "start_runner", "teacher_checkpoint"]
