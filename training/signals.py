"""Stopping a training run by signal (``train.py``'s exit statuses 75 and 128 + N)."""

from __future__ import annotations

import contextlib
import signal
import sys

EXIT_STOPPED = 75  # stopped by SIGTERM / SIGINT during training, saved (sysexits' EX_TEMPFAIL: run it again)


class SignalStop:
    """SIGTERM (a plain ``kill``, a scheduler's preemption) and SIGINT (Ctrl-C) while ``train.py`` runs. The first
    one during training stops it the way Ctrl-C does (a ``KeyboardInterrupt``: the runner saves its last completed
    iteration, ``main`` writes the exports, then exits ``EXIT_STOPPED``). Any other -- a second one, or one outside
    ``learning()`` (set-up, a stage's rebuild, the export) -- exits at once with status 128 + signal, as a
    ``SystemExit`` through the ``finally``s on the way: the temporary file of a write in progress is removed, the
    run folder's lock released, and every file written before stays whole."""

    def __init__(self) -> None:
        self.training = False  # True inside ``learning()``
        self.received: int | None = None  # the signal that stopped training
        self._previous: dict = {}

    @contextlib.contextmanager
    def learning(self):
        """The block in which the runner learns (and saves on a ``KeyboardInterrupt``)."""
        self.training = True
        try:
            yield
        finally:
            self.training = False

    def _handle(self, signum, frame) -> None:
        if self.training and self.received is None:
            self.received = signum
            raise KeyboardInterrupt(f"signal {signum}")
        print(f"\n{signal.Signals(signum).name}: stopping now, exit status {128 + signum}", file=sys.stderr)
        raise SystemExit(128 + signum)

    def __enter__(self) -> "SignalStop":
        self._previous = {sig: signal.signal(sig, self._handle) for sig in (signal.SIGTERM, signal.SIGINT)}
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._previous.items():
            signal.signal(sig, old)
