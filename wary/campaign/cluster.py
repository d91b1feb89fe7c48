"""The pool's tasks as Ray tasks on a Ray cluster (`run_tasks(..., ray=ADDRESS)`,
`wary campaign --ray ADDRESS`); Ray is the optional extra `pip install -e '.[cluster]'`.

The driver (this process) keeps the journal and the rules of wary/campaign/pool.py: each
task runs `pool.execute` on a node (its folder written as NAME.partial, renamed once
complete), its result comes back and is journaled here; a failed task is run once more.
A task's files are on the node that ran it: give DIR on a filesystem every node mounts at
the same path (NFS, a shared volume) to have them all in one place. Every node needs this
project installed at the same commit (the tasks are its classes, by reference), e.g.
`pip install -e '.[cluster]'` in the same path on each, then `ray start --address HEAD:6379`.
"""
from __future__ import annotations

from typing import Any, Callable


class ClusterError(RuntimeError):
    """No Ray, or no cluster at the address; the message says how to fix it."""


def run_on_ray(ledger: Any, address: str, execute: Callable, error_line: Callable) -> None:
    """Every task `ledger.next()` gives, as `execute(task)` on the cluster, settled into the
    ledger (the pool's Ledger; the pool passes its own `execute` and `error_line`, so this
    module needs nothing of the pool's)."""
    try:
        import ray
    except ImportError:
        raise ClusterError("--ray needs Ray: pip install -e '.[cluster]'") from None
    try:
        ray.init(address=address, logging_level="ERROR", log_to_driver=False)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise ClusterError(f"no Ray cluster at {address}: {str(exc).splitlines()[0]} "
                           f"(start one with `ray start --head`, or give its address)") from None
    try:
        # One CPU each, as one local worker; max_retries=0: the ledger retries, from scratch.
        remote = ray.remote(num_cpus=1, max_retries=0)(execute)
        slots = max(1, int(ray.cluster_resources().get("CPU", 1)))
        pending = {}
        while True:
            while len(pending) < slots and (task := ledger.next()) is not None:
                pending[remote.remote(task)] = task
            if not pending:
                return
            ready, _ = ray.wait(list(pending), num_returns=1)
            task = pending.pop(ready[0])
            try:
                ledger.settle(task, "ok", ray.get(ready[0]))
            except ray.exceptions.RayTaskError as exc:
                ledger.settle(task, "error", error_line(exc.cause or exc, task))
            except ray.exceptions.RayError as exc:   # the worker or its node died
                ledger.settle(task, "error", f"{type(exc).__name__} on the cluster (in {task.name})")
    finally:
        ray.shutdown()
