"""The one stack launcher: compose.yaml's services as local processes, from typed options.

Every command that runs the stack (`up`, `collect`, `dagger`, `soak`, `bench`, `reproduce`)
describes what it wants as a `StackConfig` and hands it here; none of them parses or fakes
another command's arguments.

- `plan_services(config, run_dir)`: compose's services, in depends_on order, each a
  `Service`: a project service's config dataclass (services/<name>/config.py), read from
  compose's command, with the config's settings applied by field name, and its bus options;
  its command line written from them. A --replace command runs as given.
- `effective_config(services)`: each planned service's every option, from its config
  dataclass, what `wary up --print-config` shows.
- `check(config, services)`: every option that can be judged before a process starts (robot
  name, duration, world, spawn, model file); `LaunchError` with one line naming what is wrong.
- `Stack`: a rendezvous (a router-mode Zenoh session on a private unix socket, the local
  stand-in for compose's router), the services started on it, a watch on nav/<robot>/**,
  and stopping them all. `secure=True`: the rendezvous is a router process
  (`common.router`) taking mutual TLS only, on loopback, with the ACL of `common.secure`;
  every service, and the launcher's watch, is its client with its own identity
  (credentials issued for the run under run_dir/secure/). A service ends with its launcher even when the launcher is
  SIGKILLed (Linux's parent-death signal).
- `run(config, run_dir)`: one run to the sim's --duration: check, start, watch, stop, the
  summary in run_dir/summary.json (with every seed in force, and whether a signal cut it short). `RunResult` says how it went.
"""
# The package: config.py (StackConfig, plan_services, check), processes.py (the rendezvous,
# Stack), launch.py (run, one_run, RunResult). Its users import from here.
from wary.stack.config import RECORDING, LaunchError, Service, StackConfig, check, effective_config, plan_services, service_config
from wary.stack.launch import RunResult, interruption_record, one_run, run
from wary.stack.processes import READY_TIMEOUT_S, Stack, interrupt_on_signals, open_rendezvous, service_line, start_secure_router

__all__ = ["RECORDING", "READY_TIMEOUT_S", "LaunchError", "RunResult", "Service", "Stack", "StackConfig", "check",
           "effective_config", "interrupt_on_signals", "interruption_record", "one_run", "open_rendezvous", "plan_services",
           "run", "service_config", "service_line", "start_secure_router"]
