"""The ``brickfit`` console command."""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="brickfit", description="brickfit: brick tracking in RGB-D frames and grasp trials")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="track a brick on a rendered approach sequence")
    demo.add_argument("--out", default="out/demo", help="folder for the picture and the JSON log")
    demo.add_argument("--mode", default="kf", choices=("single", "init", "kf"))
    demo.add_argument("--frames", type=int, default=None,
                      help="stop after this many frames (default: the whole approach, 2.0 m to 0.6 m)")
    demo.add_argument("--speed", type=float, default=0.5, help="approach speed, m/s (default 0.5)")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--colour", default="red", choices=("red", "green", "blue", "orange"))
    args = parser.parse_args(argv)
    if args.command == "demo":
        from brickfit.demo import run_demo

        return run_demo(out=args.out, mode=args.mode, frames=args.frames, seed=args.seed,
                        colour=args.colour, speed=args.speed)
    return 2


if __name__ == "__main__":
    sys.exit(main())
