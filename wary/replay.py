"""Replay a recording: into a rerun recording (default), or back onto the bus.

    wary replay RUN.mcap                      # writes RUN.rrd beside it
    wary replay RUN.mcap --save OUT.rrd --spawn
    wary replay RUN.mcap --serve-web          # web viewer, for a headless machine
    wary replay RUN.mcap --connect rerun+http://HOST:9876/proxy
    wary replay RUN.mcap --into-stack --keys 'nav/*/scan' --speed 0 --connect tcp/HOST:7447
    wary replay BAG                           # a robot's ROS 2 bag (docs/ros2.md), the same ways

What rerun shows is described in wary/viewer.py (the view `wary up --rerun` shares): the
`sim_time` timeline, a top view of the world, robot, trajectory, LiDAR beams by safety band
and collisions; plots of the commands, u against the 0.10 / 0.15 thresholds, sigma, risk
and alpha; a log of episode, collision and stop events.

The recording is read through before anything is written; the .rrd is written under a
temporary name beside it and renamed when complete, so a failed replay leaves no file and
an output that is the recording itself is refused. A truncated recording (its recorder was
killed) replays up to its last complete chunk, with one warning; one with no message left
is an error. --spawn needs a display (DISPLAY or WAYLAND_DISPLAY); without one,
--serve-web serves the viewer to a browser instead, on loopback unless --bind says where.

--connect takes either kind of address: a rerun URL (`rerun+http://...`) is the viewer to
stream to; anything else is a Zenoh endpoint for --into-stack.

A ROS 2 bag (a rosbag2 folder, or one ROS 2 .mcap or .db3) replays as the contract's
messages it holds (common.rosbag.read_contract): its scans as `nav/tb3/scan`, its
odometry, its commands as `nav/tb3/expert`, times in seconds from the bag's start.

--into-stack republishes the recorded payloads, byte for byte, on their recorded keys:
at the recorded pace times --speed, or with --speed 0 in lockstep: after each scan it waits
(up to --answer-timeout) for the stack's --answer message with that scan's seq.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from common.bus import add_bus_args, endpoints
from common.progress import Progress
from wary.errors import CommandError, Interrupted, UsageError, warnings_as_lines
from wary.places import check_output_place, make_output_place
from wary.viewer import GRPC_PORT, LOOPBACK, TIMELINE, WEB_PORT, ViewerError, open_logger, web_url


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("recording", metavar="RUN.mcap", help="a file written by services.recorder, or a ROS 2 bag")
    p.add_argument("--save", nargs="?", const="", default=None, metavar="OUT.rrd",
                   help="write a rerun file (default when no viewer is asked for; default path: "
                        "beside the recording, same stem, .rrd)")
    p.add_argument("--spawn", action="store_true", help="open rerun's native viewer")
    p.add_argument("--serve-web", action="store_true",
                   help=f"serve a web viewer (port {WEB_PORT}, data on gRPC port {GRPC_PORT}) until Ctrl-C")
    p.add_argument("--bind", default=LOOPBACK, metavar="ADDR",
                   help="with --serve-web, the address the viewer's data server listens on "
                        "(0.0.0.0: every interface, for a browser on another machine)")
    p.add_argument("--keys", default=None, metavar="EXPR",
                   help="only these keys (Zenoh expression); default all, or nav/*/scan with --into-stack")
    p.add_argument("--start", type=float, default=None, metavar="S", help="from this sim time")
    p.add_argument("--end", type=float, default=None, metavar="S", help="up to this sim time")
    g = p.add_argument_group("into the stack")
    g.add_argument("--into-stack", action="store_true", help="republish on Zenoh instead of rerun")
    g.add_argument("--speed", type=float, default=1.0, metavar="S",
                   help="pace factor of the recorded pace; 0: lockstep, each scan after the previous "
                        "one was answered")
    g.add_argument("--answer", default="cmd_vel", metavar="NAME",
                   help="with --speed 0, the topic that answers a scan (policy or risk to drive one "
                        "service alone)")
    g.add_argument("--answer-timeout", type=float, default=2.0, metavar="S",
                   help="with --speed 0, how long to wait for an answer")
    add_bus_args(p)


def run(args: argparse.Namespace) -> int:
    path = Path(args.recording)
    if not path.exists():
        raise UsageError(f"{path}: no such recording")
    if args.speed < 0:
        raise UsageError("--speed must be >= 0")
    from common.recording import RecordingError, partial_note
    from common.rosbag import BagError
    note = partial_note(path)
    if note:
        print(f"wary replay: note: {note}", file=sys.stderr)
    urls, zenoh_endpoints = _rerun_urls(args)
    try:
        # The file is read more than once (count, metadata, messages): one warning is enough.
        with warnings_as_lines("wary replay") as warned:
            if args.into_stack:
                from wary.republish import into_stack
                return into_stack(path, args, zenoh_endpoints)
            return to_rerun(path, args, urls, warned)
    except (RecordingError, BagError) as exc:   # a file it names that cannot be used (docs/cli.md)
        raise UsageError(str(exc)) from None


def _rerun_urls(args) -> tuple[list[str], list[str]]:
    """--connect values split into rerun viewer URLs and Zenoh endpoints."""
    values = endpoints(args.connect, "NAV_CONNECT")
    return [v for v in values if "://" in v], [v for v in values if "://" not in v]


def to_rerun(path: Path, args, urls: list[str], warned: list[str]) -> int:
    """The recording into rerun. The input is read through before any output is opened, and
    the .rrd is written under a temporary name and renamed at the end, so a failed replay
    leaves no file and never touches one that was there."""
    from common.recording import episodes
    from common.rosbag import is_bag, read_run
    viewer = args.spawn or args.serve_web or bool(urls)
    save = args.save or (str(path.with_suffix(".rrd")) if args.save == "" or not viewer else None)
    if save:
        check_output_place(save, "--save", folder=False)
    if save and (Path(save).resolve() == path.resolve() or (Path(save).exists() and os.path.samefile(save, path))):
        raise UsageError(f"{save}: the output would overwrite the recording it replays; name another with "
                         f"--save OUT.rrd" + ("" if path.suffix == ".mcap" else f" (is {path} an .mcap recording?)"))
    total = sum(1 for _ in read_run(path, args.keys, args.start, args.end))
    if total == 0:
        filtered = args.keys or args.start is not None or args.end is not None
        why = (" on --keys / between --start and --end" if filtered else
               ": it was cut before its first complete chunk of messages" if warned else "")
        raise CommandError(f"{path}: no messages to replay{why}")
    first = [] if is_bag(path) else episodes(path)[:1]
    partial = Path(save).with_name(f".{Path(save).name}.partial") if save else None
    if save:
        make_output_place(save, folder=False)
    try:
        logger = open_logger(path.stem, str(partial) if partial else None, args.spawn, args.serve_web, urls,
                             bind=args.bind)
    except ViewerError as exc:
        raise UsageError(str(exc)) from None
    try:
        return _log_recording(path, args, logger, first, total, save, partial)
    finally:
        if partial is not None:
            partial.unlink(missing_ok=True)


def _log_recording(path: Path, args, logger, first: list[dict], total: int, save: str | None,
                   partial: Path | None) -> int:
    from common.messages import MessageError
    from common.recording import decode
    from common.rosbag import read_run
    # The world is known from the metadata even when the file starts after the episode event.
    for meta in first:
        stamp = meta.get("stamp")
        logger.stream.set_time(TIMELINE, duration=float(stamp) if isinstance(stamp, (int, float)) else 0.0)
        logger.show_world(str(meta["world"]))
    progress, bad = Progress("replay", total, "messages"), 0
    for rec in read_run(path, args.keys, args.start, args.end):
        try:
            msg = decode(rec.key, rec.data)
        except MessageError:
            bad += 1  # what broke the contract on the bus is in the file, not in the view
        else:
            logger.log(rec.key, msg)
        progress.step()
    shown = ", ".join(f"{n} {t}" for t, n in sorted(logger.counts.items())) or "nothing"
    print(f"replayed {progress.done} messages in {progress.elapsed():.1f} s: {shown}"
          + (f"; {bad} that break the contract left out" if bad else ""), file=sys.stderr)
    stopped_by = None
    if args.serve_web:
        logger.stream.flush()
        # Its own handlers: a command started from a script's background job inherits SIGINT
        # ignored, and Ctrl-C (or SIGTERM) must end the serving all the same.
        from wary.stack import interrupt_on_signals
        with interrupt_on_signals() as interrupted:
            print(f"web viewer: {web_url(args.bind)} (Ctrl-C to stop)", file=sys.stderr)
            interrupted.wait()
        stopped_by = interrupted.signum
    try:
        logger.close()
    except RuntimeError as exc:   # a viewer that went away; the file sink is closed all the same
        print(f"warning: rerun viewer: {str(exc).strip().splitlines()[0]}", file=sys.stderr)
    if save:
        partial.replace(save)
        print(f"wrote {save}", file=sys.stderr)
    if stopped_by is not None:    # serving ends only so: the status says which signal (docs/cli.md)
        raise Interrupted(stopped_by, "the web viewer was stopped" + (f"; kept {save}" if save else ""))
    return 0

