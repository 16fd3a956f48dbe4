"""Run folders and checkpoints (docs/design.md, "Run folders and checkpoints"): the one module that
``train.py``, ``play.py`` and ``scripts/`` use to find, create and read runs.

A run folder ``<log_root>/<task>/<timestamp>[_<run_name>]/`` holds the resolved ``config.yaml`` of its first
sitting (and per ``--resume`` its sitting's ``config_resumed_<s>.yaml``, s the first iteration it trains, and the
latest of them again as ``config_resumed.yaml``), TensorBoard events, checkpoints ``model_<it>.pt`` and
``exports/``. Every file in it is written whole (``cfg.files``), so a killed run leaves only hidden
``.<name>.tmp`` files, which ``remove_unfinished_files`` clears on resume. While ``train.py`` trains it, the folder
holds ``.writer.lock`` (``run_lock``): one writer at a time.
"""

from __future__ import annotations

import contextlib
import datetime
import fcntl
import glob
import json
import os
import re
import socket

from cfg import config_diff, dump_yaml, to_dict
from cfg.files import WriteFailed, cause, write_text
from cfg.loader import yaml_load

from .runner import CheckpointMismatch, read_checkpoint

LOG_ROOT = "logs"
PER_INVOCATION = ("train.max_iterations",)  # settings of one invocation, not of the run: not a resume change


def checkpoints_newest_first(path: str) -> list[str]:
    """The ``model_<it>.pt`` files of a run folder, highest iteration first (an error if there are none)."""
    found = glob.glob(os.path.join(path, "model_*.pt"))
    if not found:
        raise FileNotFoundError(f"no checkpoint model_<it>.pt in '{path}'")
    return sorted(found, key=checkpoint_number, reverse=True)


def latest_checkpoint(path: str) -> str:
    """``path`` itself if it is a file, else the checkpoint with the highest iteration in the folder."""
    return path if os.path.isfile(path) else checkpoints_newest_first(path)[0]


def resume_checkpoint(path: str) -> str:
    """The checkpoint a ``--resume`` continues: ``path`` itself if it is a file; in a run folder the newest
    checkpoint that loads -- a truncated or damaged newer one (a crash mid-write of an old version, a full
    disk) is named and skipped."""
    if os.path.isfile(path):
        return path
    *newer, oldest = checkpoints_newest_first(path)
    for candidate in newer:
        try:
            read_checkpoint(candidate)
            return candidate
        except CheckpointMismatch as err:
            print(f"warning: {err}\n  skipping it: resuming from the next older checkpoint")
    read_checkpoint(oldest)  # none newer loads: the oldest's error, if any, is the answer
    return oldest


def resolve_run(arg: str, log_root: str, task: str) -> str:
    """A run given as a path, or as a folder name under ``<log_root>/<task>/``."""
    for candidate in (arg, os.path.join(log_root, task, arg)):
        if os.path.exists(candidate):
            return candidate
    raise FileNotFoundError(f"no run '{arg}' (looked at '{arg}' and '{os.path.join(log_root, task, arg)}')")


def new_run_dir(log_root: str, task: str, run_name: str) -> str:
    """Create a new run folder ``<log_root>/<task>/<timestamp>[_<run_name>]`` exclusively: a folder that
    exists already (another run started in the same second) gets a suffix ``-1``, ``-2``, ..."""
    stamp = datetime.datetime.now().strftime("%Y-%m-%d_%H-%M-%S")
    base = os.path.join(log_root, task, f"{stamp}_{run_name}" if run_name else stamp)
    try:
        os.makedirs(os.path.dirname(base), exist_ok=True)
    except OSError as err:  # a file in the way, a read-only disk, ...
        raise WriteFailed(f"cannot create the run folder {base}: {cause(err)}") from err
    for k in range(1000):
        path = base if k == 0 else f"{base}-{k}"
        try:
            os.mkdir(path)  # atomic: exactly one process creates a given folder
            return path
        except FileExistsError:
            continue
        except OSError as err:
            raise WriteFailed(f"cannot create the run folder {path}: {cause(err)}") from err
    raise FileExistsError(f"no free run folder name after 1000 tries at {base}")


def checkpoint_number(path: str) -> int | None:
    """k of a ``model_<k>.pt`` file name (the index of its last iteration); None for another name."""
    found = re.search(r"model_(\d+)\.pt$", os.path.basename(path))
    return int(found.group(1)) if found else None


def sitting_config_name(start: int) -> str:
    """The config file of the sitting (a ``--resume``) whose first iteration is ``start``."""
    return f"config_resumed_{start}.yaml"


def sitting_starts(run_dir: str) -> list[int]:
    """The first iterations of the run's resumed sittings that wrote their own config, ascending."""
    names = (re.fullmatch(r"config_resumed_(\d+)\.yaml", f) for f in os.listdir(run_dir)) \
        if os.path.isdir(run_dir) else ()
    return sorted(int(m.group(1)) for m in names if m)


def run_config(run_dir: str, checkpoint: str | None = None) -> str:
    """The config a run's checkpoint ``model_<k>.pt`` (default, or another file name: its latest) trained with:
    that of the last sitting starting at or before k (``config_resumed_<s>.yaml``, s <= k), ``config.yaml`` if k
    is before every resume. The latest is the last ``--resume``'s (``config_resumed.yaml``: folders from before
    the per-sitting files have only that one, which then stands for every checkpoint), else ``config.yaml``."""
    k = checkpoint_number(checkpoint) if checkpoint else None
    starts = sitting_starts(run_dir)
    if k is not None and starts:
        before = [s for s in starts if s <= k]
        return os.path.join(run_dir, sitting_config_name(before[-1]) if before else "config.yaml")
    resumed = os.path.join(run_dir, "config_resumed.yaml")
    return resumed if os.path.exists(resumed) else os.path.join(run_dir, "config.yaml")


def report_resume_changes(run_dir: str, task_cfg, checkpoint: str | None = None) -> list[str]:
    """Print how the config of this invocation differs from the one the resumed ``checkpoint`` (default the run's
    latest) trained with. A resumed run takes its settings from the task file and this command line, not from
    the run folder, so a dropped override shows up here instead of silently changing the run."""
    path = run_config(run_dir, checkpoint)
    if not os.path.exists(path):
        print(f"warning: {run_dir} has no config.yaml; cannot compare the resumed settings")
        return []
    with open(path) as f:
        old = yaml_load(f) or {}
    changes = config_diff(old, to_dict(task_cfg))
    per_invocation = [c for c in changes if c.split(":", 1)[0] in PER_INVOCATION]
    changes = [c for c in changes if c not in per_invocation]
    if changes:
        print(f"resuming with {len(changes)} setting(s) changed from {os.path.basename(path)}:")
        print("\n".join(f"  {line}" for line in changes))
    if per_invocation:
        print("this invocation: " + "; ".join(per_invocation))
    return changes


def remove_unfinished_files(run_dir: str) -> list[str]:
    """Remove the temporary files (``cfg.files``: ``.<name>.tmp``) a killed run left in its folder; every
    finished file was renamed into place whole, so these are all that a kill -9 can leave behind."""
    left = sorted(glob.glob(os.path.join(run_dir, ".*.tmp")) + glob.glob(os.path.join(run_dir, "*", ".*.tmp")))
    for path in left:
        os.remove(path)
    if left:
        print(f"removed {len(left)} unfinished file(s) of an interrupted run: "
              + ", ".join(os.path.relpath(p, run_dir) for p in left))
    return left


def write_config(run_dir: str, task_cfg, name: str = "config.yaml") -> None:
    write_text(os.path.join(run_dir, name), dump_yaml(task_cfg))


def read_run_config(run_dir: str, checkpoint: str | None = None) -> dict | None:
    """The plain config (``run_config``) a run's checkpoint (default its latest) trained with; None if the folder
    has none."""
    path = run_config(run_dir, checkpoint)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return yaml_load(f) or {}


LOCK_FILE = ".writer.lock"


class RunLocked(RuntimeError):
    """A run folder that another process is writing."""


@contextlib.contextmanager
def run_lock(run_dir: str):
    """Hold the run folder's writer lock: ``<run_dir>/.writer.lock``, holding the writer's pid and host, locked
    with ``flock`` for as long as the block runs. A folder locked by a live process is ``RunLocked`` naming it; the
    file of a writer that died (kill -9, a crash: the kernel drops its ``flock``) is taken over with a warning. On
    leaving the block (normally, by an exception, or by the ``SystemExit`` of a signal) the file is removed."""
    path = os.path.join(run_dir, LOCK_FILE)
    fd = _lock(path)
    try:
        previous = os.read(fd, 4096).decode(errors="replace").strip()
        if previous:
            print(f"warning: {path}: taking over the lock of {_holder(previous)}, which ended without releasing it")
        me = json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                         "since": datetime.datetime.now().isoformat(timespec="seconds")})
        os.ftruncate(fd, 0)
        os.pwrite(fd, (me + "\n").encode(), 0)
        yield path
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.remove(path)  # before the unlock: a process that opened this file retries on the new one
        os.close(fd)


def _lock(path: str) -> int:
    """An open descriptor of ``path`` holding its exclusive ``flock``; ``RunLocked`` when another process has it."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 4096).decode(errors="replace").strip()
            os.close(fd)
            raise RunLocked(f"{os.path.dirname(path)} is being written by {_holder(holder)} (lock file {path}): a run "
                            "folder has one writer; wait for it to end or stop it") from None
        with contextlib.suppress(FileNotFoundError):
            if os.path.samestat(os.fstat(fd), os.stat(path)):
                return fd
        os.close(fd)  # the holder removed the file between our open and lock: lock the one there now


def _holder(text: str) -> str:
    """'pid <pid> on <host> (since <time>)' of a lock file's contents."""
    try:
        who = json.loads(text)
        return f"pid {who['pid']} on {who['host']} (since {who['since']})"
    except (ValueError, KeyError, TypeError):
        return f"another process (lock contents {text!r})" if text else "another process"
