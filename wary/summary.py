"""What a run did, from the messages it put on the bus: the summary `wary up` prints.

Pure: feed it decoded messages with the topic they came on (the key's last segment) and the
wall-clock time they were received; ask for `figures()` or `table()`. The same code
summarises a live run and a recording.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from common.contract import U_HIGH  # the seed's tau_h: "% of ticks with u > 0.15"
from common.robot import MAX_V


@dataclass
class RunSummary:
    # Scan-to-command latency is read off the watcher's receipt times, which only mean
    # something on the wall clock: in lockstep the next scan follows each command at once
    # and the watcher's callbacks queue behind its own work, so it is left out there.
    measure_latency: bool = True
    odom: list[tuple[float, float, float, float]] = field(default_factory=list)  # stamp, x, y, v
    clearance: list[float] = field(default_factory=list)   # the sim's ground truth, m (10: nothing in reach)
    collisions: list[dict] = field(default_factory=list)
    scans_received_at: dict[int, float] = field(default_factory=dict)
    latencies_ms: list[float] = field(default_factory=list)
    commands: list[dict] = field(default_factory=list)
    policy: list[dict] = field(default_factory=list)
    risk: list[float] = field(default_factory=list)
    expert_v: list[float] = field(default_factory=list)
    episodes: list[dict] = field(default_factory=list)
    distance_m: float = 0.0   # these two kept as messages come, so the live status costs nothing
    stops: int = 0
    first_tick_at: float | None = None   # receipt times of the first and the last odometry
    last_tick_at: float | None = None

    def add(self, topic: str, msg: dict, t_recv: float) -> None:
        if topic == "odom":
            if self.odom:
                self.distance_m += math.hypot(msg["x"] - self.odom[-1][1], msg["y"] - self.odom[-1][2])
            self.odom.append((msg["stamp"], msg["x"], msg["y"], msg["v"]))
            if "clearance" in msg and msg.get("clearance_known", True):   # a real robot has no ground truth
                self.clearance.append(msg["clearance"])
            self.first_tick_at = t_recv if self.first_tick_at is None else self.first_tick_at
            self.last_tick_at = t_recv
        elif topic == "scan":
            self.scans_received_at[msg["seq"]] = t_recv
            if len(self.scans_received_at) > 10_000:   # keep the map bounded on long runs
                self.scans_received_at.pop(next(iter(self.scans_received_at)))
        elif topic == "cmd_vel":
            self.commands.append(msg)
            self.stops += msg["reason"] != "ok"
            t_scan = self.scans_received_at.pop(msg["seq"], None)
            if t_scan is not None and self.measure_latency:
                self.latencies_ms.append((t_recv - t_scan) * 1e3)
        elif topic == "policy":
            self.policy.append(msg)
        elif topic == "risk":
            self.risk.append(msg["risk"])
        elif topic == "expert":
            self.expert_v.append(msg["v"])
        elif topic == "collision":
            self.collisions.append(msg)
        elif topic == "episode":
            self.episodes.append(msg)

    @property
    def sim_time_s(self) -> float:
        """Simulated seconds from the first odometry to the last."""
        return self.odom[-1][0] - self.odom[0][0] if self.odom else 0.0

    def live(self, duration: float = 0.0) -> str:
        """The run so far in one line (wary up's status line); cheap whatever the run's length.
        `duration`: the simulated seconds the run is to last (0: until stopped)."""
        sim = self.sim_time_s
        u = self.policy[-1].get("u") if self.policy else None
        return (f"sim {sim:.1f}" + (f"/{duration:g}" if duration else "") + " s"
                f"  distance {self.distance_m:.2f} m  collisions {len(self.collisions)}"
                f"  stops {self.stops}  u " + ("n/a" if u is None else f"{u:.3f}"))

    def figures(self) -> dict:
        """Every figure of the summary, as plain numbers (None where the run had no data)."""
        f: dict = {"ticks": len(self.odom), "collisions": len(self.collisions)}
        if self.odom:
            arr = np.array(self.odom)
            f["sim_time_s"] = float(self.sim_time_s)
            f["distance_m"] = self.distance_m
            ticking_s = self.last_tick_at - self.first_tick_at
            # Simulated over wall-clock seconds while the sim ticked (the start-up left out).
            f["real_time_factor"] = f["sim_time_s"] / ticking_s if ticking_s > 0 else None
            f["mean_speed"] = float(np.mean(np.abs(arr[:, 3])))
            if self.clearance:
                f["min_clearance_m"] = float(min(self.clearance))
        if self.policy:
            f["mean_policy_speed"] = _mean([m["v"] for m in self.policy])
            us = [m["u"] for m in self.policy if m.get("u") is not None]
            if us:
                u = np.array(us)
                f.update(u_mean=float(u.mean()), u_std=float(u.std()), u_min=float(u.min()),
                         u_max=float(u.max()), u_high_pct=float(100 * np.mean(u > U_HIGH)))
            familiar = [m["familiarity"] for m in self.policy if m.get("familiarity") is not None]
            if familiar:
                f["unfamiliar_pct"] = float(100 * np.mean(unfamiliar_ticks(np.array(familiar))))
        if self.commands:
            f["mean_final_speed"] = _mean([m["v"] for m in self.commands])
            f["on_time_pct"] = float(100 * np.mean([m["reason"] == "ok" for m in self.commands]))
            f["stops"] = {r: sum(m["reason"] == r for m in self.commands) for r in ("stale", "invalid")}
            if f.get("mean_policy_speed"):
                f["speed_reduction_pct"] = 100 * (1 - f["mean_final_speed"] / f["mean_policy_speed"])
            f.update(_recoveries(self.commands))
            # A recovery's command is not the matrix's: what the shield took is judged on the rest.
            shielded = [m for m in self.commands if "shield" in m and m["reason"] == "ok"
                        and m.get("recovery", "none") == "none"]
            if shielded:
                # The matrix's command is alpha times the policy's mean, clamped (the contract);
                # what the shield took is the rest of the speed below it.
                asked = sum(min(abs(m["alpha"] * m["v_policy"]), MAX_V) for m in shielded)
                f["shield_pct"] = float(100 * np.mean([m["shield"] != "none" for m in shielded]))
                f["shield_speed_given_up_pct"] = (100 * (1 - sum(abs(m["v"]) for m in shielded) / asked)
                                                  if asked > 0 else 0.0)
        if self.risk:
            f["mean_risk"] = _mean(self.risk)
        if self.expert_v:
            f["mean_expert_speed"] = _mean(self.expert_v)
        if self.latencies_ms:
            lat = np.array(self.latencies_ms)
            f["latency_p50_ms"] = float(np.percentile(lat, 50))
            f["latency_p99_ms"] = float(np.percentile(lat, 99))
        return f

    def table(self, head: list[tuple[str, str]] = ()) -> str:
        """The summary as aligned rows; `head`: (name, value) rows to put first (what was run)."""
        f = self.figures()
        rows = [*head, ("sim time", _fmt(f.get("sim_time_s"), "{:.1f} s")),
                ("ticks", str(f["ticks"])),
                ("distance", _fmt(f.get("distance_m"), "{:.2f} m")),
                ("mean speed (odometry)", _fmt(f.get("mean_speed"), "{:.3f} m/s")),
                ("collisions", str(f["collisions"]))]
        if "mean_expert_speed" in f:
            rows.append(("mean expert command", _fmt(f["mean_expert_speed"], "{:.3f} m/s")))
        if "mean_policy_speed" in f:
            rows.append(("mean policy speed", _fmt(f["mean_policy_speed"], "{:.3f} m/s")))
        if "mean_final_speed" in f:
            rows += [("mean final speed", _fmt(f["mean_final_speed"], "{:.3f} m/s")),
                     ("speed reduction", _fmt(f.get("speed_reduction_pct"), "{:.1f} %")),
                     ("ticks answered on time", _fmt(f["on_time_pct"], "{:.1f} %")),
                     ("stops (stale / invalid)", f"{f['stops']['stale']} / {f['stops']['invalid']}")]
        if "shield_pct" in f:
            rows += [("ticks the shield changed", f"{f['shield_pct']:.1f} %"),
                     ("speed given up to the shield", f"{f['shield_speed_given_up_pct']:.1f} %")]
        if "recoveries" in f:
            rows.append(("recoveries from stuck (time)", f"{f['recoveries']} ({f['recovery_s']:.1f} s)"))
            if f["gave_up_at_s"] is not None:
                rows.append(("gave up stuck, stopped at", f"sim {f['gave_up_at_s']:.1f} s"))
        if "u_mean" in f:
            rows += [("u mean +- std", f"{f['u_mean']:.4f} +- {f['u_std']:.4f}"),
                     ("u min / max", f"{f['u_min']:.4f} / {f['u_max']:.4f}"),
                     (f"ticks with u > {U_HIGH}", f"{f['u_high_pct']:.1f} %")]
        if "unfamiliar_pct" in f:
            rows.append(("ticks in unfamiliar surroundings", f"{f['unfamiliar_pct']:.1f} %"))
        if "mean_risk" in f:
            rows.append(("mean R", f"{f['mean_risk']:.3f}"))
        if "latency_p50_ms" in f:
            rows.append(("scan-to-command p50 / p99 (as seen by wary up)", f"{f['latency_p50_ms']:.2f} / {f['latency_p99_ms']:.2f} ms"))
        width = max(len(k) for k, _ in rows)
        return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


# A building is new for a while, not for one scan: a tick is unfamiliar when the policy's
# familiarity (navpolicy/reference.py: 1 taught, 0 unlike anything taught) averaged over the
# last FAMILIARITY_WINDOW scans is below one half.
FAMILIARITY_WINDOW = 50      # scans: 10 s at 5 Hz (chosen over 25 on docs/driver.md's validation sets)
UNFAMILIAR_BELOW = 0.5


def unfamiliar_ticks(familiarity: np.ndarray) -> np.ndarray:
    """(N,) bool: each tick's mean familiarity over the window that ends at it is below one half."""
    sums = np.cumsum(np.concatenate([[0.0], familiarity]))
    n = np.arange(1, len(familiarity) + 1)
    start = np.maximum(n - FAMILIARITY_WINDOW, 0)
    return (sums[n] - sums[start]) / (n - start) < UNFAMILIAR_BELOW


def _recoveries(commands: list[dict]) -> dict:
    """The arbiter's recoveries (cmd_vel's recovery_event): how many started, the simulated
    seconds from each start to its end (a run ending mid-recovery counts to its last command),
    and when it gave up on a stuck robot; nothing when the arbiter ran without recovery."""
    if not any("recovery" in m for m in commands):
        return {}
    count, total, started, gave_up = 0, 0.0, None, None
    for m in commands:
        event = m.get("recovery_event", "none")
        if event == "start":
            count, started = count + 1, m["stamp"]
        elif event == "end" and started is not None:
            total, started = total + m["stamp"] - started, None
        elif event == "give_up" and gave_up is None:
            gave_up = m["stamp"]
    if started is not None:
        total += commands[-1]["stamp"] - started
    return {"recoveries": count, "recovery_s": total, "gave_up_at_s": gave_up}


def _mean(values) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def _fmt(value, pattern: str) -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) else pattern.format(value)
