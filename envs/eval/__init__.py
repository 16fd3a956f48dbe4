"""The evaluation suite of SPEC 7: paths, runs, rollouts, metrics and reports (used by ``play.py``)."""

from .metrics import tracking_metrics
from .report import markdown_tables, records, write_outputs
from .rollout import Trace, rollout
from .suites import STATES, SUITES, Commander, Run, build_runs, with_starts

__all__ = ["STATES", "SUITES", "Commander", "Run", "Trace", "build_runs", "markdown_tables", "records", "rollout",
           "tracking_metrics", "with_starts", "write_outputs"]
