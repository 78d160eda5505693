"""E1, the thesis's Figure 12, with ground truth: a red brick 1 m from a camera 0.70 m high,
25 yaws from -90 to 90 degrees, Kinect-like noise on; single, init and kf (on a short static
sequence per yaw). Per yaw and method: RMS (eq. 12) both ways (brickfit's, from the points
to the model within 5 cm, and the thesis's, from every model point to the dense points),
estimates per second, centre and long-axis errors against ground truth, validity.

    python bench/e1_detection.py [--frames 5]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim.protocols import THESIS_YAWS_DEG, detection_sequence  # noqa: E402

MODES = brickfit.MODES


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=5, help="frames per yaw (kf runs over all)")
    args = ap.parse_args()
    rows = []
    print(f"E1: {len(THESIS_YAWS_DEG)} yaws x {args.frames} frames", flush=True)
    print(f"{'yaw':>6} | " + " | ".join(f"{m:>6} valid  c mm  a deg  rms mm  est/s" for m in MODES))
    for i, yaw in enumerate(THESIS_YAWS_DEG):
        r = common.render(detection_sequence(np.radians(yaw), frames=args.frames, seed=1000 + i))
        row = {"yaw_deg": float(yaw)}
        cells = []
        for mode in MODES:
            if mode == "kf":
                recs = common.track(r, mode, thesis_rms=True)
                last = recs[-1]
                steady = [x["wall_s"] for x in recs if not x["reinitialized"]] or [x["wall_s"] for x in recs]
                res = {"valid": last["valid"], "all_valid": all(x["valid"] for x in recs),
                       "rms_m": last["rms_m"], "thesis_rms_m": last.get("thesis_rms_m"),
                       "estimates_per_s": 1.0 / float(np.median(steady)),
                       "centre_error_m": last.get("centre_error_m"),
                       "long_axis_error_rad": last.get("long_axis_error_rad"), "frames": recs}
            else:
                recs = [common.track(r, mode, frames=[k], thesis_rms=True)[0] for k in range(len(r.frames))]
                valid = [x for x in recs if x["valid"]]
                res = {"valid": len(valid) == len(recs), "valid_frames": len(valid),
                       "rms_m": float(np.median([x["rms_m"] for x in recs])),
                       "thesis_rms_m": float(np.median([x["thesis_rms_m"] for x in valid])) if valid else None,
                       "estimates_per_s": 1.0 / float(np.median([x["wall_s"] for x in recs])),
                       "centre_error_m": float(np.median([x["centre_error_m"] for x in valid])) if valid else None,
                       "long_axis_error_rad": float(np.median([x["long_axis_error_rad"] for x in valid])) if valid else None,
                       "frames": recs}
            row[mode] = res
            c = f"{res['centre_error_m'] * 1e3:5.1f}" if res["centre_error_m"] is not None else "    -"
            a = f"{np.degrees(res['long_axis_error_rad']):6.2f}" if res["long_axis_error_rad"] is not None else "     -"
            cells.append(f"{'':>6} {str(res['valid']):>5} {c} {a} {res['rms_m'] * 1e3:7.2f} {res['estimates_per_s']:6.0f}")
        rows.append(row)
        print(f"{yaw:6.1f} | " + " | ".join(cells), flush=True)

    summary = {}
    for mode in MODES:
        c = [row[mode]["centre_error_m"] for row in rows if row[mode]["centre_error_m"] is not None]
        a = [row[mode]["long_axis_error_rad"] for row in rows if row[mode]["long_axis_error_rad"] is not None]
        summary[mode] = {
            "valid_yaws": sum(row[mode]["valid"] for row in rows),
            "median_centre_error_m": float(np.median(c)) if c else None,
            "max_centre_error_m": float(np.max(c)) if c else None,
            "median_long_axis_error_rad": float(np.median(a)) if a else None,
            "max_long_axis_error_rad": float(np.max(a)) if a else None,
            "mean_rms_m": float(np.mean([row[mode]["rms_m"] for row in rows])),
            "mean_thesis_rms_m": float(np.mean([row[mode]["thesis_rms_m"] for row in rows
                                                if row[mode]["thesis_rms_m"] is not None])),
            "median_estimates_per_s": float(np.median([row[mode]["estimates_per_s"] for row in rows])),
        }
        s = summary[mode]
        print(f"{mode:6s}: valid {s['valid_yaws']}/25, centre median {1e3 * (s['median_centre_error_m'] or np.nan):.2f} "
              f"max {1e3 * (s['max_centre_error_m'] or np.nan):.1f} mm, axis median "
              f"{np.degrees(s['median_long_axis_error_rad'] or np.nan):.2f} deg, mean RMS {s['mean_rms_m'] * 1e3:.2f} mm "
              f"(thesis's direction {s['mean_thesis_rms_m'] * 1e3:.2f} mm), "
              f"{s['median_estimates_per_s']:.0f} estimates/s")
    common.write_json("e1_detection.json", {"summary": summary, "yaws": rows})
    plot(rows)


def plot(rows: list[dict]) -> None:
    plt = common.pyplot()
    yaw = [r["yaw_deg"] for r in rows]
    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    style = {"single": ("tab:red", "ICP (single)"), "init": ("tab:orange", "Init+ICP"), "kf": ("tab:blue", "KF+ICP")}

    def series(mode, key, scale=1.0):
        return [r[mode][key] * scale if r[mode][key] is not None else np.nan for r in rows]

    for mode, (colour, label) in style.items():
        ax[0, 0].plot(yaw, series(mode, "thesis_rms_m", 1e3), "o-", color=colour, label=label, ms=4)
        ax[0, 1].plot(yaw, series(mode, "estimates_per_s"), "o-", color=colour, label=label, ms=4)
        ax[1, 0].semilogy(yaw, series(mode, "centre_error_m", 1e3), "o-", color=colour, label=label, ms=4)
        ax[1, 1].semilogy(yaw, [np.degrees(v) for v in series(mode, "long_axis_error_rad")], "o-",
                          color=colour, label=label, ms=4)
    ax[0, 0].axhline(2.8, color="gray", ls="--", lw=1, label="thesis mean RMS 2.8 mm")
    ax[0, 1].axhline(20, color="gray", ls="--", lw=1, label="thesis ~20 est/s")
    ax[0, 0].set_ylabel("RMS, eq. (12), model to points [mm]")
    ax[0, 1].set_ylabel("estimates per second")
    ax[1, 0].set_ylabel("centre error vs truth [mm]")
    ax[1, 1].set_ylabel("long-axis error vs truth [deg]")
    for a in ax.flat:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    for a in ax[1]:
        a.set_xlabel("brick yaw [deg]")
    common.save_figure(fig, "e1_detection.png", "E1 (thesis Fig. 12): red brick 1 m ahead, camera 0.70 m high "
                       "(ground-truth errors of invalid estimates omitted)")


if __name__ == "__main__":
    main()
