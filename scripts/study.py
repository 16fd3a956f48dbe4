"""Rerun a study of the paper's claims (docs/results/claims.md): its training runs one after another, the
protocol evaluation of each, then a table of the mean and spread over seeds.

    python scripts/study.py twist_vs_pose              # train what is missing or unfinished, evaluate, summarise
    python scripts/study.py twist_vs_pose --dry-run    # the commands it would run, and nothing else
    python scripts/study.py --list                     # the studies and their training time
    python scripts/study.py twist_vs_pose --archive checkpoints/studies   # keep its runs in the repository
    cp -rn checkpoints/studies/. logs/studies/         # ... and put them back in a fresh clone

A study is a file ``cfg/studies/<name>.yaml`` (``StudyCfg``): the variants (a task and overrides each), the
seeds, each run's training wall time, ``play.py``'s arguments and the metrics of the table. The run of variant
``v`` and seed ``s`` is named ``<v>_s<s>`` (a variant may list its own seeds, or name a trained ``checkpoint`` that
is evaluated as it is, e.g. the shipped policy as a baseline) and lives in ``logs/studies/<task>/<timestamp>_<v>_s<s>`` (train.py's
folder), found again by its name, so two studies that name the same run share it. Its ``study_run.json`` records
what it is (task, overrides, seed) and whether train.py finished its budget: a run of that name with another
task, overrides or seed is an error; a larger ``minutes`` trains it on.

Resumable: an unfinished run is resumed from its last checkpoint (train.py saves every ``save_interval``
iterations, and on Ctrl-C or SIGTERM, which the study passes on and waits out: exit 75, the study stops there; a
run stopped before its first checkpoint starts again); an evaluation (``<run>/eval_<study>/``, play.py on the
run's newest checkpoint) is done once per checkpoint and arguments (``study_eval.json`` is written when it has
finished). The summary goes to ``logs/studies/<study>.md`` and is printed: per variant, suite, state and speed,
the metric's mean over each seed's runs and starts, then the mean and sample standard deviation of those over
the seeds, and falls/starts summed over every seed; then the iterations each run trained, a run far below its
variant's other runs marked **short** (trained beside other work: not comparable).

``--archive DIR`` copies what resuming, re-evaluating and re-summarising the study need and nothing more into
``DIR/<task>/<run folder>/`` (study_run.json, the configs, the newest checkpoint, the TensorBoard events
gzipped, and each ``eval_*/``'s metrics.json, tables and study_eval.json), plus the summary: logs/ is not in
the repository and a study spans sessions. A run archived before is replaced whole (written beside, then
renamed over it).
"""

from __future__ import annotations

import argparse
import glob
import gzip
import json
import math
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
from dataclasses import dataclass

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from cfg.files import write_text  # noqa: E402
from cfg.loader import ConfigError, closest, from_dict, load_yaml  # noqa: E402

STUDY_DIR = os.path.join(ROOT, "cfg", "studies")
LOG_ROOT = os.path.join(ROOT, "logs", "studies")
EXIT_STOPPED = 75  # train.py: stopped by a signal, saved (128 + N: stopped at once by signal N; --resume goes on)


@dataclass(frozen=True)
class VariantCfg:
    task: str
    overrides: tuple[str, ...] = ()
    seeds: tuple[int, ...] | None = None  # this variant's seeds (default: the study's)
    checkpoint: str | None = None  # a trained policy evaluated as it is (e.g. a shipped one): nothing is trained


@dataclass(frozen=True)
class StudyCfg:
    description: str
    variants: dict[str, VariantCfg]
    seeds: tuple[int, ...]
    minutes: float  # each run's training wall time (train.max_minutes)
    evaluate: tuple[str, ...]  # play.py's arguments
    metrics: tuple[str, ...] = ("dr", "dtheta", "dr_dot")
    train_args: tuple[str, ...] = ()  # further train.py arguments of every run

    def __post_init__(self) -> None:
        if not self.variants or not self.seeds:
            raise ValueError("a study needs at least one variant and one seed")
        if not self.minutes > 0:
            raise ValueError(f"minutes must be > 0, got {self.minutes}")


@dataclass
class Run:
    variant: str
    seed: int
    spec: VariantCfg
    folder: str | None = None  # None: not started

    @property
    def name(self) -> str:
        return f"{self.variant}_s{self.seed}"

    @property
    def fixed(self) -> bool:
        return self.spec.checkpoint is not None

    @property
    def identity(self) -> dict:
        return {"task": self.spec.task, "overrides": list(self.spec.overrides), "seed": self.seed}


def studies() -> list[str]:
    return sorted(os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(STUDY_DIR, "*.yaml")))


def load_study(name: str, check_variants: bool = False) -> StudyCfg:
    """The study's file, checked; with ``check_variants`` every variant's task and overrides are loaded too (a
    typo is an error before any training starts)."""
    path = os.path.join(STUDY_DIR, f"{name}.yaml")
    if not os.path.isfile(path):
        raise ConfigError(f"no study '{name}' in cfg/studies/; closest: {closest(name, studies())} (all: {studies()})")
    study = from_dict(StudyCfg, load_yaml(path), f"cfg/studies/{name}.yaml")
    if check_variants:
        from envs.tasks import load_task

        for variant, spec in study.variants.items():
            if spec.checkpoint and not os.path.isfile(os.path.join(ROOT, spec.checkpoint)):
                raise ConfigError(f"cfg/studies/{name}.yaml, variant '{variant}': no checkpoint {spec.checkpoint}")
            try:
                load_task(spec.task, list(spec.overrides))
            except ConfigError as err:
                raise ConfigError(f"cfg/studies/{name}.yaml, variant '{variant}': {err}") from None
    return study


def find_folder(log_root: str, run: Run) -> str | None:
    """The run's folder (the newest of that name), checked against what its study_run.json records; a fixed
    checkpoint's evaluations go to ``<log_root>/<task>/<run name>``."""
    if run.fixed:
        return os.path.join(log_root, run.spec.task, run.name)
    folder = newest_started(log_root, run)
    if folder is None:
        return None
    recorded = read_record(folder)
    if not recorded:
        raise ConfigError(f"{folder} holds checkpoints but no study_run.json (not a study's run, or its study was "
                          f"killed before train.py returned): write study_run.json {json.dumps(run.identity)} into "
                          "it to adopt it as this run, or move it away")
    if {k: recorded.get(k) for k in run.identity} != run.identity:
        raise ConfigError(f"{folder} is the run '{run.name}' of {recorded}, not of {run.identity}: rename the "
                          "variant or move that folder away")
    return folder


def newest_started(log_root: str, run: Run) -> str | None:
    """The newest folder of the run's name that holds a checkpoint (one stopped before its first checkpoint has
    nothing to resume: the run starts again)."""
    found = sorted(glob.glob(os.path.join(log_root, run.spec.task, f"*_{run.name}")))
    return found[-1] if found and checkpoint(found[-1]) else None


def checkpoint(folder: str) -> str | None:
    """The run folder's newest checkpoint ``model_<it>.pt`` (None: none yet)."""
    found = [(int(m.group(1)), p) for p in glob.glob(os.path.join(folder, "model_*.pt"))
             if (m := re.fullmatch(r"model_(\d+)\.pt", os.path.basename(p)))]
    return max(found)[1] if found else None


def read_record(folder: str) -> dict:
    path = os.path.join(folder, "study_run.json")
    return json.load(open(path)) if os.path.isfile(path) else {}


def train_command(study: StudyCfg, run: Run, log_root: str) -> list[str]:
    common = ["--seed", str(run.seed), "--max_minutes", str(study.minutes), *study.train_args, *run.spec.overrides]
    if run.folder is None:
        return [sys.executable, os.path.join(ROOT, "train.py"), "--task", run.spec.task, "--log_root", log_root,
                "--run_name", run.name, *common]
    return [sys.executable, os.path.join(ROOT, "train.py"), "--task", run.spec.task, "--resume", run.folder, *common]


def trained(study: StudyCfg, run: Run) -> bool:
    if run.fixed:
        return True
    record = read_record(run.folder) if run.folder else {}
    return bool(record.get("done")) and record.get("minutes", 0) >= study.minutes


def call(cmd: list[str]) -> int:
    """Run a tool to its end: Ctrl-C (which the tool receives too: train.py saves, then exits 75) and SIGTERM
    (passed on to it) wait until it has stopped, so its files are whole."""
    child = subprocess.Popen(cmd, cwd=ROOT)
    previous = signal.signal(signal.SIGTERM, lambda *_: child.send_signal(signal.SIGTERM))
    try:
        while True:
            try:
                return child.wait()
            except KeyboardInterrupt:
                continue  # the child got the same SIGINT: let it save and exit
    finally:
        signal.signal(signal.SIGTERM, previous)


def stopped(status: int) -> bool:
    """train.py / play.py stopped by a signal (its run resumes from its last checkpoint)."""
    return status == EXIT_STOPPED or status > 128 or status < 0


def train(study: StudyCfg, run: Run, log_root: str, dry_run: bool) -> int:
    """Train (or resume) one run to its budget; its exit status (0 done). The run folder records what it is
    (``study_run.json``) as soon as train.py has returned."""
    cmd = train_command(study, run, log_root)
    print(" ".join(cmd), flush=True)
    if dry_run:
        return 0
    status = call(cmd)
    run.folder = run.folder or newest_started(log_root, run)
    if run.folder is not None:
        write_text(os.path.join(run.folder, "study_run.json"),
                   json.dumps({**run.identity, "minutes": study.minutes, "done": status == 0}, indent=1))
    return status


def evaluate(study_name: str, study: StudyCfg, run: Run, dry_run: bool) -> tuple[str | None, int]:
    """The run's protocol records (metrics.json) and play.py's exit status. Evaluated once per checkpoint and
    arguments: ``study_eval.json``, written after play.py finished, names both; a run trained on since, changed
    arguments or an evaluation that did not finish (play.py writes metrics.json batch by batch) evaluate again."""
    out = os.path.join(run.folder or "<run>", f"eval_{study_name}")
    metrics, marker = os.path.join(out, "metrics.json"), os.path.join(out, "study_eval.json")
    policy = run.spec.checkpoint if run.fixed else (checkpoint(run.folder) if run.folder else None) or "<checkpoint>"
    done = {"checkpoint": os.path.relpath(os.path.join(ROOT, policy), ROOT), "evaluate": list(study.evaluate)}
    if os.path.isfile(marker) and os.path.isfile(metrics) and json.load(open(marker)) == done:
        return metrics, 0
    cmd = [sys.executable, os.path.join(ROOT, "play.py"), "--checkpoint", policy, "--out", out, "--overwrite",
           "--no-progress", *study.evaluate]
    print(" ".join(cmd), flush=True)
    if dry_run:
        return None, 0
    status = call(cmd)
    if status != 0 or not os.path.isfile(metrics):
        return None, status
    write_text(marker, json.dumps(done, indent=1))
    return metrics, 0


def metric_value(record: dict, metric: str) -> float | None:
    """A record's metric; ``a.b`` reads ``record["a"]["b"]`` (e.g. ``swing_ratio.LH``, one foot's peak swing
    height against the commanded)."""
    value = record
    for key in metric.split("."):
        value = value.get(key) if isinstance(value, dict) else None
    return value


def mean_sd(values: list[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (0 for one value)."""
    mean = sum(values) / len(values)
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0.0
    return mean, sd


def cell(means: list[float]) -> str:
    """``mean +- sd (n)`` of per-seed means; one seed has no spread."""
    if not means:
        return "n/a"
    mean, sd = mean_sd(means)
    return f"{mean:.4g} +- {sd:.2g} ({len(means)})" if len(means) > 1 else f"{mean:.4g} (1)"


def trained_iterations(folder: str | None) -> int | None:
    """The iterations the run trained: its newest checkpoint's number + 1 (model_<it>.pt is iteration it's)."""
    newest = checkpoint(folder) if folder else None
    return int(re.fullmatch(r"model_(\d+)\.pt", os.path.basename(newest)).group(1)) + 1 if newest else None


def summary(study_name: str, study: StudyCfg, records: dict[tuple[str, int], list[dict]],
            iterations: dict[tuple[str, int], int] | None = None) -> str:
    """The study's table: per variant, suite, state and speed, each metric's mean +- sample sd over seeds of the
    per-seed means over that row's runs and starts (in brackets the number of seeds with a value), and
    falls/starts over all seeds; then the iterations each run trained in its wall time (``iterations``)."""
    head = "| variant | suite | state | speed | " + " | ".join(study.metrics) + " | falls/starts |"
    lines = [f"# {study_name}", "", study.description.strip(), "", "Each cell: mean +- sd over seeds (seeds).", "",
             head, "|" + "---|" * (len(study.metrics) + 5)]
    row = lambda r: (r["suite"], r["state"], r.get("speed"))  # noqa: E731
    for variant in study.variants:
        keys = sorted({row(r) for (v, _), rs in records.items() if v == variant for r in rs}, key=str)
        for key in keys:
            per_seed = [[r for r in rs if row(r) == key] for (v, _), rs in records.items() if v == variant]
            cells = [cell([sum(vals) / len(vals) for rs in per_seed
                           if (vals := [x for r in rs if (x := metric_value(r, metric)) is not None])])
                     for metric in study.metrics]
            falls, starts = sum(int(r.get("falls", 0)) for rs in per_seed for r in rs), sum(map(len, per_seed))
            suite, state, speed = key
            lines.append(f"| {variant} | {suite} | {state} | {speed} | " + " | ".join(cells) + f" | {falls}/{starts} |")
    if iterations:
        lines += ["", f"Iterations trained in {study.minutes:g} min, per seed:"]
        short = short_runs(iterations)
        for variant in study.variants:
            done = sorted((seed, n) for (v, seed), n in iterations.items() if v == variant)
            if done:
                mark = lambda seed: ", **short**" if (variant, seed) in short else ""  # noqa: E731
                lines.append(f"- {variant}: " + ", ".join(f"{n} (seed {seed}{mark(seed)})" for seed, n in done))
        if short:
            lines += ["", f"**short**: fewer than {SHORT_SHARE:.0%} of the median iterations of its variant's "
                          "other runs in the same wall time (trained beside other work?): its scores are not "
                          "comparable; retrain it alone (delete its folder and rerun the study)."]
    return "\n".join(lines) + "\n"


SHORT_SHARE = 0.6  # a run below this share of its variant's other runs' median iterations ran on a shared machine


def short_runs(iterations: dict[tuple[str, int], int]) -> set[tuple[str, int]]:
    """The (variant, seed) runs that trained fewer than SHORT_SHARE x the median iterations of the variant's other
    runs (a wall-time budget on a machine shared with other work gives fewer iterations, not a worse method); the
    run itself is left out of its median, so one of two seeds at half the other's is marked."""
    return {(variant, seed) for (variant, seed), n in iterations.items()
            if (others := [m for (v, s), m in iterations.items() if v == variant and s != seed])
            and n < SHORT_SHARE * statistics.median(others)}


KEEP_IN_EVAL = ("metrics.json", "study_eval.json", "*.md")


def archive_run(folder: str, dest_root: str) -> str:
    """Copy the run folder's kept files into ``dest_root/<task>/<folder name>`` (see the module's docstring)."""
    task, name = os.path.basename(os.path.dirname(folder)), os.path.basename(folder)
    dest = os.path.join(dest_root, task, name)
    tmp = f"{dest}.archiving-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    keep = [*glob.glob(os.path.join(folder, "config*.yaml")), os.path.join(folder, "study_run.json")]
    if (newest := checkpoint(folder)) is not None:
        keep.append(newest)
    for path in keep:
        shutil.copy2(path, tmp)
    for events in glob.glob(os.path.join(folder, "events.out.tfevents.*")):
        target = os.path.join(tmp, os.path.basename(events) + ("" if events.endswith(".gz") else ".gz"))
        with open(events, "rb") as src, gzip.open(target, "wb") as out:
            shutil.copyfileobj(src, out)
    for evaluation in glob.glob(os.path.join(folder, "eval_*")):
        os.makedirs(os.path.join(tmp, os.path.basename(evaluation)))
        for pattern in KEEP_IN_EVAL:
            for path in glob.glob(os.path.join(evaluation, pattern)):
                shutil.copy2(path, os.path.join(tmp, os.path.basename(evaluation)))
    old = f"{dest}.replaced-{os.getpid()}"
    if os.path.lexists(dest):
        os.replace(dest, old)
    os.replace(tmp, dest)
    shutil.rmtree(old, ignore_errors=True)
    return dest


def archive(study_name: str, runs: list[Run], log_root: str, dest_root: str) -> int:
    """Archive every started run of the study and its summary; a run that is not the study's yet (training,
    before its study_run.json) is left out and named; returns 0."""
    for run in runs:
        try:
            folder = None if run.fixed else find_folder(log_root, run)
        except ConfigError as err:
            print(f"{run.name}: not archived: {err}")
            continue
        if folder is not None:
            print(f"{run.name}: {archive_run(folder, dest_root)}")
    summary_file = os.path.join(log_root, f"{study_name}.md")
    if os.path.isfile(summary_file):
        os.makedirs(dest_root, exist_ok=True)
        shutil.copy2(summary_file, os.path.join(dest_root, f"{study_name}.md"))
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", nargs="?", help="a file cfg/studies/<study>.yaml")
    p.add_argument("--list", action="store_true", help="list the studies")
    p.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    p.add_argument("--log_root", default=LOG_ROOT)
    p.add_argument("--archive", metavar="DIR", help="copy the study's runs (what resuming and summarising need) and "
                   "its summary into DIR, e.g. checkpoints/studies; trains and evaluates nothing")
    args = p.parse_args(argv)
    args.log_root = os.path.abspath(args.log_root)  # train.py and play.py run in the repository root
    if args.list or not args.study:
        for name in studies():
            s = load_study(name)
            runs = sum(len(v.seeds or s.seeds) for v in s.variants.values() if v.checkpoint is None)
            print(f"{name}: {runs} runs x {s.minutes:g} min = {runs * s.minutes / 60:.1f} h -- {s.description.strip()}")
        return 0
    study = load_study(args.study, check_variants=True)
    runs = [Run(v, s, spec) for v, spec in study.variants.items() for s in (spec.seeds or study.seeds)]
    if args.archive:
        return archive(args.study, runs, args.log_root, os.path.abspath(args.archive))
    failed, records, iterations = [], {}, {}
    for i, run in enumerate(runs):
        run.folder = find_folder(args.log_root, run)
        print(f"[{i + 1}/{len(runs)}] {run.name} ({run.spec.task})", flush=True)
        if not trained(study, run):
            status = train(study, run, args.log_root, args.dry_run)
            if stopped(status):
                print(f"stopped during {run.name}: run the same command again to go on", flush=True)
                return EXIT_STOPPED
            if status != 0:
                failed.append(f"{run.name}: train.py exited {status}")
                continue
        metrics, status = evaluate(args.study, study, run, args.dry_run)
        if stopped(status):
            print(f"stopped while evaluating {run.name}: run the same command again to go on", flush=True)
            return EXIT_STOPPED
        if metrics is None:
            failed.append(f"{run.name}: not evaluated (play.py exited {status})") if not args.dry_run else None
            continue
        records[(run.variant, run.seed)] = json.load(open(metrics))
        if not run.fixed and (n := trained_iterations(run.folder)) is not None:
            iterations[(run.variant, run.seed)] = n
    if not args.dry_run:
        text = summary(args.study, study, records, iterations)
        write_text(os.path.join(args.log_root, f"{args.study}.md"), text)
        print(text)
    if failed:
        print(f"{len(failed)} of {len(runs)} runs incomplete:\n  " + "\n  ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
