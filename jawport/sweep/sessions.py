"""Engine sessions of one process: opened once per worker thread, reused by every sample.

An engine's session holds what its samples share (the model read once, the FMU instance, the
DART skeleton); it is opened on first use from the sweep's base and closed with the process's
part of the sweep. In a serial run the pipeline owns the :class:`Sessions`; on a dask worker
the sweep's worker plugin (:mod:`jawport.sweep.worker_plugin`) does, so nothing is kept in
module state. A worker with several threads gets one session per thread (an FMU instance
runs one sample at a time).
"""

from __future__ import annotations

import threading

from jawport.sweep.base import SweepBase
from jawport.sweep.engines import load_function


class Sessions:
    """The sessions of one base in this process, one per thread."""

    def __init__(self, base: SweepBase):
        self.base = base
        self.local = threading.local()
        self.opened: list = []
        self.lock = threading.Lock()

    def session(self, open_session: str):
        found = getattr(self.local, "session", None)
        if found is None:
            found = load_function(open_session)(self.base)
            self.local.session = found
            with self.lock:
                self.opened.append(found)
        return found

    def close(self) -> None:
        with self.lock:
            opened, self.opened = self.opened, []
        for session in opened:
            session.close()
