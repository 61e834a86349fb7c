"""The dask worker plugin that carries a sweep's base to every worker and owns its sessions.

Registered by the dask executor before the first sample is submitted and removed after the
last, it reaches every worker of the cluster, including one that joins or is restarted by its
nanny mid-sweep. Its name holds the base's digest, so two sweeps on one cluster do not meet.
"""

from __future__ import annotations

from distributed import WorkerPlugin

from jawport.sweep.base import SweepBase
from jawport.sweep.sessions import Sessions

PREFIX = "jawport-sweep-"


def plugin_name(base_digest: str) -> str:
    return PREFIX + base_digest[:24]


class SweepPlugin(WorkerPlugin):
    def __init__(self, base: SweepBase):
        self.base = base
        self.name = plugin_name(base.digest)
        self.sessions: Sessions | None = None

    def setup(self, worker) -> None:
        self.sessions = Sessions(self.base)

    def teardown(self, worker) -> None:
        if self.sessions is not None:
            self.sessions.close()


def worker_sessions(base_digest: str) -> Sessions:
    """The sessions of the sweep whose base has ``base_digest``, on the worker running this task."""
    from distributed import get_worker

    return get_worker().plugins[plugin_name(base_digest)].sessions
