"""The evaluation suite: paths, runs, rollouts, metrics and reports (used by ``play.py``)
(docs/design.md, "Evaluation protocol").

From Python, an own path through the same machinery as ``play.py --path``::

    path = PosePath("wave", times, xyz, quat)        # or PosePath.from_callable("wave", f, duration) / load_path
    runs = with_starts(build_runs([], ["standing"], [path]), 32)
    trace = rollout(env, policy, runs, seed=env.cfg.sim.seed)   # env: one env per run (play.make_env)
    recs = records(trace)                             # + perturbations: play.make_env(..., perturb.parse("latency=1"))
"""

from deploy.trajectories import PosePath, load_path

from .metrics import tracking_metrics
from .report import markdown_tables, records, write_outputs
from .rollout import Trace, rollout
from .suites import STATES, SUITES, Commander, Run, build_runs, duration_batches, with_starts

__all__ = ["STATES", "SUITES", "Commander", "PosePath", "Run", "Trace", "build_runs", "duration_batches", "markdown_tables", "records", "rollout",
           "load_path", "tracking_metrics", "with_starts", "write_outputs"]
