"""The campaign pool: tasks run in worker processes, each result journaled once, resumable.

    from wary.campaign.pool import run_tasks
    from wary.campaign.tasks import StackRun, Training
    results = run_tasks([StackRun("tb3-0", StackConfig(...), out / "runs" / "tb3-0"), ...],
                        journal=out / "journal.jsonl")
    results["tb3-0"]        # the task's result dict, or {"error": "..."} if it failed twice

A task is a picklable frozen dataclass with `name` (unique in the campaign), `folder`
(Path | None: where its files go) and `run(folder) -> dict` (a JSON-able result), executed in
a worker process. The pool, not the task, makes a folder appear whole or not at all: the
task writes into `<folder>.partial` (made empty first); only once `run` has returned is it
renamed to `folder`, then the result journaled. Tasks without a folder write their files
atomically themselves (a model is saved by `navpolicy.modelfile.save_model`, which is).

Journal: one JSON line per finished task, `{"name", "task", "result"}`, appended with one
write and fsynced; `task` is a digest of the task's repr, so a journal left by a different
campaign under the same names is refused instead of mixed in. Killed at any moment (SIGKILL
included) and started again with the same tasks, the pool keeps what was journaled, drops a
torn last line, removes every `*.partial` folder and every folder whose result was not
journaled, and runs the rest: every task finishes exactly once.

Workers: spawned (not forked: torch, MuJoCo and Zenoh hold threads and locks a forked child
must not inherit), one task at a time each, in their own session (a Ctrl-C at the terminal
reaches the pool only, which kills them: a task interrupted half-way is never journaled)
and killed by the kernel if the pool dies (Linux's parent-death signal), which takes down
the stack services each task started (theirs). A failed task (an exception, or its worker
died) is run once more from scratch; failing again, its result is `{"error": ...}`, and it
is not journaled, so the next start tries it again.

`default_workers()` is what pays on this machine (docs/campaigns.md has the measurement).
`run_tasks(..., ray=ADDRESS)` runs the same tasks as Ray tasks on a cluster instead, under
the same journal (wary/campaign/cluster.py).
"""
from __future__ import annotations

import ctypes
import hashlib
import json
import multiprocessing as mp
import os
import shutil
import signal
import sys
import traceback
from multiprocessing.connection import wait
from pathlib import Path
from typing import Callable, Iterable, Protocol

RETRIES = 1   # a failed task is run once more from scratch (a stack's teardown has died once in a while)


class Task(Protocol):
    name: str
    folder: Path | None

    def run(self, folder: Path | None) -> dict: ...


class PoolError(RuntimeError):
    """Tasks or a journal the pool cannot run; the message says which and how to fix it."""


# Called after each task that finished in this call: (done, total, name, result), `done`
# counting the tasks journaled before too.
Progress = Callable[[int, int, str, dict], None]


def default_workers() -> int:
    """One worker per core: a lockstep stack is a chain of processes that leaves a core idle
    much of each tick, so two stacks on two cores gain; more than one per core did not
    (docs/campaigns.md)."""
    return max(1, os.cpu_count() or 1)


def task_digest(task: Task) -> str:
    """What identifies a task's parameters in the journal: a dataclass's repr is its fields."""
    return hashlib.sha256(repr(task).encode()).hexdigest()[:16]


def partial_folder(folder: Path) -> Path:
    return folder.with_name(folder.name + ".partial")


# -- the journal -----------------------------------------------------------------------

def read_journal(journal: Path) -> dict[str, dict]:
    """name -> {"task", "result"} of every whole line; a torn last line (the pool killed
    mid-write) is cut off the file, so the next append starts on a line of its own."""
    if not journal.exists():
        return {}
    raw = journal.read_bytes()
    whole = raw[:raw.rfind(b"\n") + 1]
    entries = {}
    for number, line in enumerate(whole.splitlines(), 1):
        try:
            entry = json.loads(line)
            entries[entry["name"]] = {"task": entry["task"], "result": entry["result"]}
        except (ValueError, KeyError, TypeError):
            raise PoolError(f"{journal}:{number} is not a journal line; the file is not a campaign "
                            f"journal (give a new folder, or delete it to start over)") from None
    if len(whole) < len(raw):
        with open(journal, "r+b") as f:
            f.truncate(len(whole))
            os.fsync(f.fileno())
    return entries


def append_journal(journal: Path, name: str, digest: str, result: dict) -> None:
    line = json.dumps({"name": name, "task": digest, "result": result}, sort_keys=True) + "\n"
    fd = os.open(journal, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line.encode())
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_tree(folder: Path) -> None:
    """Every file under `folder`, then the folders, on disk before the rename publishes it."""
    for path in sorted(folder.rglob("*"), reverse=True) + [folder]:
        if (path.is_file() or path.is_dir()) and not path.is_symlink():
            _fsync(path)


# -- the worker side -------------------------------------------------------------------

def _die_with_pool(pool_pid: int) -> None:
    if sys.platform.startswith("linux"):
        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, signal.SIGKILL)
    if os.getppid() != pool_pid:     # the pool died before the signal was armed
        os._exit(1)


def execute(task: Task) -> dict:
    """One task as a worker runs it: into `<folder>.partial`, renamed to `folder` once done."""
    if task.folder is None:
        return task.run(None)
    folder = Path(task.folder)
    partial = partial_folder(folder)
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    result = task.run(partial)
    _fsync_tree(partial)
    shutil.rmtree(folder, ignore_errors=True)
    os.replace(partial, folder)
    _fsync(folder.parent)    # the rename itself
    return result


def error_line(exc: BaseException, task: Task) -> str:
    last = traceback.format_exception_only(type(exc), exc)[-1].strip()
    return f"{last} (in {type(task).__name__} {task.name})"


def _worker(conn, pool_pid: int) -> None:
    os.setsid()
    _die_with_pool(pool_pid)
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        try:
            conn.send(("ok", execute(task)))
        except Exception as exc:
            conn.send(("error", error_line(exc, task)))


class _Worker:
    def __init__(self, context):
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_worker, args=(child, os.getpid()), daemon=True)
        self.process.start()
        child.close()
        self.task: Task | None = None

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join()
        self.conn.close()


# -- the pool ----------------------------------------------------------------------------

def _check_names(tasks: list[Task]) -> None:
    seen = set()
    for task in tasks:
        if task.name in seen:
            raise PoolError(f"two tasks are named {task.name!r}: every task needs a name of its own")
        seen.add(task.name)
    folders = [Path(t.folder).resolve() for t in tasks if t.folder is not None]
    if len(set(folders)) < len(folders):
        raise PoolError("two tasks write into the same folder: give every task a folder of its own")


def _clear_unjournaled(tasks: list[Task], done: dict[str, dict]) -> None:
    for task in tasks:
        if task.folder is not None:
            shutil.rmtree(partial_folder(Path(task.folder)), ignore_errors=True)
            if task.name not in done:
                shutil.rmtree(task.folder, ignore_errors=True)


class Ledger:
    """The tasks left to run and the results so far: what the local pool and a Ray cluster
    (wary/campaign/cluster.py) both draw tasks from and settle them into."""

    def __init__(self, tasks: list[Task], journal: Path, progress: Progress | None):
        _check_names(tasks)
        self.journal, self.progress = journal, progress
        journal.parent.mkdir(parents=True, exist_ok=True)
        self.digests = {t.name: task_digest(t) for t in tasks}
        done = read_journal(journal)
        for name, entry in done.items():
            if name in self.digests and entry["task"] != self.digests[name]:
                raise PoolError(f"{journal} holds a task {name!r} with other parameters: it belongs to another "
                                f"campaign (give a new folder, or delete it to start over)")
        self.results = {n: e["result"] for n, e in done.items() if n in self.digests}
        _clear_unjournaled(tasks, self.results)
        self.todo = [t for t in tasks if t.name not in self.results]
        self.tries = {t.name: 0 for t in self.todo}
        self.total = len(tasks)

    def next(self) -> Task | None:
        if not self.todo:
            return None
        task = self.todo.pop(0)
        self.tries[task.name] += 1
        return task

    def settle(self, task: Task, status: str, value) -> None:
        """A task's outcome: journaled if "ok"; an "error" (a one-line reason) is queued again
        once, then kept as {"error": value}."""
        if status == "ok":
            append_journal(self.journal, task.name, self.digests[task.name], value)
        elif self.tries[task.name] <= RETRIES:
            self.todo.insert(0, task)
            return
        else:
            value = {"error": value}
        self.results[task.name] = value
        if self.progress is not None:
            self.progress(len(self.results), self.total, task.name, value)


def run_tasks(tasks: Iterable[Task], journal: Path, workers: int | None = None,
              progress: Progress | None = None, ray: str | None = None) -> dict[str, dict]:
    """Run every task not yet in `journal` on `workers` processes (None: default_workers()),
    or with `ray` (a cluster's address) as Ray tasks; name -> result of every task, in the
    tasks' order (journaled results included)."""
    tasks = list(tasks)
    ledger = Ledger(tasks, Path(journal), progress)
    if ray is not None:
        from wary.campaign.cluster import run_on_ray

        run_on_ray(ledger, ray, execute, error_line)
    elif ledger.todo:
        _run_local(ledger, min(workers or default_workers(), len(ledger.todo)))
    return {t.name: ledger.results[t.name] for t in tasks}


def _run_local(ledger: Ledger, workers: int) -> None:
    context = mp.get_context("spawn")
    pool: list[_Worker] = []
    try:
        pool = [_Worker(context) for _ in range(workers)]
        while True:
            for w in pool:
                if w.task is None:
                    w.task = ledger.next()
                    if w.task is not None:
                        w.conn.send(w.task)
            busy = [w for w in pool if w.task is not None]
            if not busy:
                return
            ready = wait([w.conn for w in busy] + [w.process.sentinel for w in busy])
            for i, w in enumerate(pool):
                if w.task is None or not (w.conn in ready or w.process.sentinel in ready):
                    continue
                task, w.task = w.task, None
                try:
                    status, value = w.conn.recv()
                except (EOFError, OSError):
                    w.process.join()
                    status, value = "error", f"its worker died (exit code {w.process.exitcode}) in {task.name}"
                    w.kill()
                    pool[i] = _Worker(context)
                ledger.settle(task, status, value)
    finally:
        for w in pool:
            w.kill()
