"""The evaluation suite in the env (docs/design.md, "Evaluation protocol"): rollouts, metrics and reports
(the suites themselves, their commander and the metrics' definition are torch-free, shared with the deploy
loop: ``deploy.suites``, ``deploy.commander``, ``deploy.metrics``; ``evaluation`` runs them from a
checkpoint).

From Python, an own path through the same machinery as ``play.py --path``::

    path = PosePath("wave", times, xyz, quat)        # or PosePath.from_callable("wave", f, duration) / load_path
    runs = with_starts(build_runs([], ["standing"], [path]), 32)
    trace = rollout(env, policy, runs, seed=env.cfg.sim.seed)   # env: one env per run (evaluation.make_env)
    recs = records(trace)                             # + perturbations: make_env(..., perturb.parse("latency=1"))
"""

from deploy.commander import Commander
from deploy.suites import STATES, SUITES, Run, Suite, build_runs, duration_batches, with_starts
from deploy.trajectories import PosePath, load_path

from .arrays import TorchOps
from .metrics import tracking_metrics
from .report import markdown_tables, records, write_outputs
from .rollout import Trace, rollout

__all__ = ["STATES", "SUITES", "Commander", "PosePath", "Run", "Suite", "TorchOps", "Trace", "build_runs", "duration_batches",
           "load_path", "markdown_tables", "records", "rollout", "tracking_metrics", "with_starts", "write_outputs"]
