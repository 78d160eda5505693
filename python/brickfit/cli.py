"""The ``brickfit`` console command."""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence


def main(argv: Optional[Sequence[str]] = None) -> int:
    from brickfit._core import COLOURS, MODES
    from brickfit.strategy import SCENES, STRATEGIES

    parser = argparse.ArgumentParser(
        prog="brickfit", description="brickfit: brick tracking in RGB-D frames and grasp trials")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="track a brick on a rendered approach sequence")
    demo.add_argument("--out", default="out/demo", help="folder for the picture and the JSON log")
    demo.add_argument("--mode", default="kf", choices=MODES)
    demo.add_argument("--frames", type=int, default=None,
                      help="stop after this many frames (default: the whole approach, 2.0 m to 0.6 m)")
    demo.add_argument("--speed", type=float, default=0.5, help="approach speed, m/s (default 0.5)")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--colour", default="red", choices=COLOURS)
    _rerun_options(demo)
    pile = sub.add_parser("stockpile", help="track every brick of a rendered stockpile as the camera drives past")
    pile.add_argument("--out", default="out/stockpile", help="folder for tracks.jsonl, summary.json, overlay.png")
    pile.add_argument("--seed", type=int, default=0)
    pile.add_argument("--duration", type=float, default=6.0, help="seconds of driving past (default 6)")
    pile.add_argument("--frames", type=int, default=None, help="stop after this many frames")
    pile.add_argument("--video", action="store_true", help="also tracks.avi, every frame with the boxes")
    track = sub.add_parser("track", help="track every brick in a recording (ROS 1/2 bag, MCAP, TUM RGB-D folder)")
    track.add_argument("input", help="a ROS 1 .bag, a ROS 2 bag (folder, .db3 or .mcap), an .mcap file, or a TUM folder")
    track.add_argument("--out", default="out/track", help="folder for tracks.jsonl, <id>_<colour>.tum, summary.json")
    track.add_argument("--colours", default=",".join(COLOURS), help="comma-separated (default all four)")
    track.add_argument("--mode", default="multi", choices=("multi",) + tuple(MODES),
                       help="multi: every brick of each colour, with identities (default); single, init, kf: "
                            "the thesis's tracker, the largest brick of each colour")
    track.add_argument("--every", type=int, default=1, help="track every N-th frame")
    track.add_argument("--rgb-topic", default=None)
    track.add_argument("--depth-topic", default=None)
    track.add_argument("--info-topic", default=None)
    track.add_argument("--intrinsics", default=None, metavar="FX,FY,CX,CY", help="pixels; for a TUM folder")
    track.add_argument("--camera-height", type=float, default=0.7, help="metres above the ground (default 0.7)")
    track.add_argument("--camera-pitch", type=float, default=45.0, help="degrees down (default 45)")
    track.add_argument("--video", action="store_true", help="also tracks.avi with the boxes drawn")
    _rerun_options(track)
    sample = sub.add_parser("sample", help="write the package's sample recording (rendered, RealSense-style topics)")
    sample.add_argument("--out", default="out/sample", help="the bag to write (a folder for ROS 2, a .bag for ROS 1)")
    sample.add_argument("--kind", default="mcap", choices=("mcap", "ros2", "ros1"),
                        help="ROS 2 with MCAP storage (default), ROS 2 sqlite3, or ROS 1")
    sample.add_argument("--seconds", type=float, default=2.0)
    trials = sub.add_parser("trials", help="randomised grasp trials in the simulator")
    trials.add_argument("--n", type=int, default=10, help="number of trials")
    trials.add_argument("--strategy", default="nonstop", choices=STRATEGIES,
                        help="paper: the thesis's Fig. 11; nonstop: its Fig. 18 (default)")
    trials.add_argument("--seed", type=int, default=0, help="first trial's seed (then +1 each)")
    trials.add_argument("--out", default="out/trials", help="folder for trials.jsonl, summary.json, pictures")
    trials.add_argument("--workers", type=int, default=1, help="trials run in parallel")
    trials.add_argument("--backend", default="local", choices=("local", "ray"),
                        help="local: a process pool here (default); ray: Ray tasks (the .[cluster] extra), on the "
                             "cluster at --ray-address or a local Ray with --workers CPUs")
    trials.add_argument("--ray-address", default=None, metavar="ADDR",
                        help="an existing Ray cluster: 'auto' on one of its nodes, or ray://HOST:10001")
    trials.add_argument("--colour", default=None, choices=COLOURS,
                        help="the brick's colour (default red); with --scene stockpile, the same as --target")
    trials.add_argument("--scene", default="single", choices=SCENES,
                        help="single: one brick (default); stockpile: an MBZIRC-like pile of 14 bricks in four "
                             "colours, rows touching, a second layer, from which the robot picks the nearest free "
                             "brick of --target without disturbing the others")
    trials.add_argument("--target", default=None, choices=COLOURS, metavar="COLOUR",
                        help="with --scene stockpile: the colour to pick (red or green; blue and orange are beyond this arm's reach from a stand-off clear of the pile)")
    trials.add_argument("--resolution", default="640x480", help="camera WIDTHxHEIGHT (default 640x480)")
    trials.add_argument("--video", action="store_true", help="also a video of the first trial: the wrist camera with the fit beside a third-person "
                             "view, every frame")
    _rerun_options(trials, "the first trial ")
    trials.add_argument("--delay-by-compute", action="store_true",
                        help="the tracker's output acts only after its measured compute time (simulation time)")
    trials.add_argument("--appearance", default="rendered", choices=("rendered", "painted"),
                        help="the camera's colours: the renderer's (default) or painted foam with sensor noise "
                             "(docs/faults.md)")
    trials.add_argument("--time-limit", type=float, default=600.0, metavar="S",
                        help="wall-clock seconds a trial may run before it is killed and recorded as "
                             "failed (default 600)")
    trials.add_argument("--resume", metavar="DIR", default=None,
                        help="continue the run in DIR (its run.json and trials.jsonl) with its own settings; "
                             "the other options but --workers are ignored")
    trials.add_argument("--odometry-drift", type=float, default=0.02, metavar="D",
                        help="wheel odometry error, metres per metre driven, heading drift in proportion "
                             "(default 0.02; 0 = exact)")
    wall = sub.add_parser("wall", help="seeded wall builds in the simulator (MBZIRC's wall; docs/wall.md)")
    wall.add_argument("--seed", type=int, default=0, help="first build's seed (then +1 each)")
    wall.add_argument("--builds", type=int, default=1, help="number of builds")
    wall.add_argument("--out", default="out/wall", help="folder for builds.jsonl, summary.json, top_view.png")
    wall.add_argument("--layers", type=int, default=1, help="layers of the MBZIRC pattern (seeded; default 1)")
    wall.add_argument("--pattern", default=None, metavar="FILE",
                      help="a pattern file (JSON: {\"layers\": [[colour, ...], ...], \"orange\": [0, ...]}) "
                           "instead of MBZIRC's rule")
    wall.add_argument("--workers", type=int, default=1, help="builds run in parallel")
    wall.add_argument("--video", action="store_true",
                      help="also a video of the first build: the wrist camera beside a view of the arena")
    wall.add_argument("--time-per-brick", type=float, default=90.0, metavar="S",
                      help="simulation seconds a build may take, per brick of its pattern (default 90)")
    wall.add_argument("--odometry-drift", type=float, default=0.01, metavar="D",
                      help="wheel odometry error, metres per metre driven (default 0.01)")
    wall.add_argument("--sight", action="store_true",
                      help="look at the wall's base from the approach point before driving in (off by default: "
                           "measured worse over 10 seeds, docs/wall.md)")
    wall.add_argument("--rerun-save", default=None, metavar="FILE.rrd",
                      help="the first build as a rerun recording (the robot, the wrist camera at 5 Hz, every "
                           "brick's true pose, the slots, the net's stage), to open later with `rerun FILE.rrd`")
    args = parser.parse_args(argv)
    if args.command == "wall":
        from brickfit.sim.wall import load_pattern
        from brickfit.wallbuild.loop import BuildConfig
        from brickfit.wallbuild.runner import run_builds

        if args.rerun_save:
            _require_rerun(parser)
        try:
            pattern = load_pattern(args.pattern) if args.pattern is not None else None
            base = BuildConfig(layers=args.layers if pattern is None else len(pattern.layers), pattern=pattern,
                               odometry_drift=args.odometry_drift, time_per_brick=args.time_per_brick, sight=args.sight)
            summary = run_builds(args.builds, args.seed, args.out, args.workers, base, video=args.video,
                                 rerun_save=args.rerun_save)
        except ValueError as e:
            parser.error(str(e))
        print(f"{summary['builds_complete']}/{summary['builds']} builds complete; "
              f"{summary['bricks_placed']}/{summary['bricks_requested']} bricks placed, "
              f"{summary['bricks_within_tolerance']} within 3 cm and 2 deg; files in {args.out}")
        return 0 if summary["builds_complete"] == summary["builds"] else 1
    if args.command == "trials":
        from brickfit.trials import TrialConfig, resume_trials, run_trials

        if args.ray_address is not None and args.backend != "ray":
            parser.error("--ray-address: only with --backend ray")
        if args.ray_address is not None and args.rerun:
            parser.error("--rerun with --ray-address: the viewer would open on the node that runs the trial; "
                         "use --rerun-save FILE.rrd on a file system the nodes share")
        if args.backend == "ray":
            try:
                from brickfit.trials.ray_backend import _ray

                _ray()
            except ImportError as e:
                parser.error(str(e))
        from brickfit.trials.ray_backend import RayConnectionError

        if args.resume is not None:
            try:
                summary = resume_trials(args.resume, args.workers, backend=args.backend, ray_address=args.ray_address)
            except (ValueError, RayConnectionError) as e:
                parser.error(str(e))
            return _trials_exit_code(summary)

        try:
            width, height = (int(v) for v in args.resolution.lower().split("x"))
        except ValueError:
            parser.error(f"--resolution: expected WIDTHxHEIGHT, got {args.resolution!r}")
        try:
            if args.target is not None and args.scene != "stockpile":
                parser.error("--target: only with --scene stockpile (a single brick is --colour)")
            if args.target is not None and args.colour is not None and args.target != args.colour:
                parser.error(f"--target {args.target} and --colour {args.colour}: give one of them")
            base = TrialConfig(colour=args.target or args.colour or "red", width=width, height=height,
                               delay_by_compute=args.delay_by_compute, odometry_drift=args.odometry_drift,
                               appearance=args.appearance, scene=args.scene)
        except ValueError as e:
            parser.error(str(e))
        if args.rerun or args.rerun_save:
            _require_rerun(parser)
        try:
            summary = run_trials(args.n, args.strategy, args.seed, args.out, args.workers, base, video=args.video,
                                 time_limit_s=args.time_limit, rerun=args.rerun, rerun_save=args.rerun_save,
                                 backend=args.backend, ray_address=args.ray_address)
        except RayConnectionError as e:
            parser.error(str(e))
        return _trials_exit_code(summary)
    if args.command == "track":
        from brickfit.recordings.readers import RecordingError
        from brickfit.recordings.track import run_track

        intr = None
        if args.intrinsics is not None:
            try:
                intr = tuple(float(v) for v in args.intrinsics.split(","))
            except ValueError:
                parser.error(f"--intrinsics: expected fx,fy,cx,cy in pixels, got {args.intrinsics!r}")
        try:
            summary = run_track(args.input, args.out, [c for c in args.colours.split(",") if c], args.every,
                                args.rgb_topic, args.depth_topic, args.info_topic, intr,  # type: ignore[arg-type]
                                args.camera_height, args.camera_pitch, args.video, mode=args.mode,
                                rerun=args.rerun, rerun_save=args.rerun_save)
        except ImportError as e:
            parser.error(str(e))
        except RecordingError as e:
            print(f"brickfit track: {e}", file=sys.stderr)
            return 1
        except ValueError as e:
            parser.error(str(e))
        st = summary["stages_s"]
        print(f"{summary['frames']} frames, bricks {summary['bricks']}; {summary['frames_per_s']:.0f} frames/s (ms per "
              f"frame: read {1e3 * st['read']:.2f}, decode {1e3 * st['decode']:.2f}, track {1e3 * st['track']:.2f}, "
              f"write {1e3 * st['write']:.2f}); wrote {args.out}/")
        return 0
    if args.command == "sample":
        from pathlib import Path

        from brickfit.recordings.writer import write_sample

        if Path(args.out).exists():
            parser.error(f"--out: {args.out} exists; remove it or name another")
        if not 0.1 <= args.seconds <= 60:
            parser.error(f"--seconds: expected 0.1 to 60, got {args.seconds}")
        print(f"wrote {write_sample(args.out, args.seconds, kind=args.kind)}")
        return 0
    if args.command == "stockpile":
        from brickfit.stockpile_demo import run_stockpile

        try:
            return run_stockpile(out=args.out, seed=args.seed, duration=args.duration, video=args.video,
                                 frames=args.frames)
        except ValueError as e:
            parser.error(str(e))
    if args.command == "demo":
        from brickfit.demo import run_demo

        try:
            return run_demo(out=args.out, mode=args.mode, frames=args.frames, seed=args.seed,
                            colour=args.colour, speed=args.speed, rerun=args.rerun, rerun_save=args.rerun_save)
        except ImportError as e:
            parser.error(str(e))
    return 2


def _require_rerun(parser: argparse.ArgumentParser) -> None:
    """A usage error saying what to install when rerun-sdk (the .[rerun] extra) is missing."""
    try:
        from brickfit.viewer import _rerun

        _rerun()
    except ImportError as e:
        parser.error(str(e))


def _rerun_options(parser: argparse.ArgumentParser, what: str = "") -> None:
    parser.add_argument("--rerun", action="store_true", help=f"{what}in a rerun viewer it spawns (the .[rerun] extra)")
    parser.add_argument("--rerun-save", default=None, metavar="FILE.rrd",
                        help=f"{what}as a rerun recording, to open later with `rerun FILE.rrd`")


def _trials_exit_code(summary: dict) -> int:
    """130 after Ctrl-C (the shell's convention), 1 when a trial failed, else 0."""
    if summary["interrupted"]:
        return 130
    return 0 if summary["successes"] == summary["n"] else 1


if __name__ == "__main__":
    sys.exit(main())
