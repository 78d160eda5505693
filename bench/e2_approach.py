"""E2, the thesis's Figures 13-14: the camera approaches the brick from 2 m to 0.6 m at
constant speed (0.5 m/s, 30 frames/s, fixed attitude); kf mode. Per frame: distance, the
estimate against the truth, estimates per second (raw and averaged over 3 frames, as Fig. 14).

    python bench/e2_approach.py [--speed 0.5]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
from brickfit.sim.protocols import approach_sequence  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--speed", type=float, default=0.5, help="m/s")
    args = ap.parse_args()
    r = common.render(approach_sequence(speed=args.speed, seed=21), "approach")
    recs = common.track(r, "kf")
    per_frame = []
    for rec, f, T in zip(recs, r.frames, r.truths):
        T_world_brick = f.T_world_camera @ T
        dist = float(np.linalg.norm(T_world_brick[:2, 3] - f.T_world_camera[:2, 3]))
        row = {"t_s": f.stamp, "distance_m": dist, "true_position_camera_m": T[:3, 3].tolist(), **rec}
        per_frame.append(row)
    rate = np.array([1.0 / x["wall_s"] for x in per_frame])
    avg3 = np.convolve(rate, np.ones(3) / 3, mode="same")
    for row, a in zip(per_frame, avg3):
        row["estimates_per_s"] = 1.0 / row["wall_s"]
        row["estimates_per_s_avg3"] = float(a)
    summary = common.summarise(recs)
    summary["speed_m_s"] = args.speed
    summary["reinitialisations"] = int(sum(x["reinitialized"] for x in recs))
    print(f"E2: {summary['valid']}/{summary['frames']} frames valid, re-initialisations {summary['reinitialisations']}, "
          f"median centre error {summary['median_centre_error_m'] * 1e3:.2f} mm (p90 {summary['p90_centre_error_m'] * 1e3:.2f}), "
          f"median long-axis error {np.degrees(summary['median_long_axis_error_rad']):.2f} deg, "
          f"{summary['estimates_per_s']:.0f} estimates/s (thesis: ~40)")
    common.write_json("e2_approach.json", {"summary": summary, "frames": per_frame})
    plot(per_frame)


def plot(rows: list[dict]) -> None:
    plt = common.pyplot()
    t = np.array([r["t_s"] for r in rows])
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    ax[0].plot(t, [r["distance_m"] for r in rows], "k-", label="horizontal distance to the brick (truth)")
    ax[0].plot(t, [r["true_position_camera_m"][2] for r in rows], "b-", lw=4, alpha=0.35,
               label="brick centre z in the camera frame, truth")
    valid = [r for r in rows if r["valid"]]
    ax[0].plot([r["t_s"] for r in valid], [r["position_camera_m"][2] for r in valid], "r.", ms=3,
               label="... estimated (kf)")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("[m]")
    ax[0].legend(fontsize=8)
    ax[1].plot([r["distance_m"] for r in valid], [r["centre_error_m"] * 1e3 for r in valid], "b.-", label="centre [mm]")
    ax[1].plot([r["distance_m"] for r in valid], [np.degrees(r["long_axis_error_rad"]) for r in valid], "g.-",
               label="long axis [deg]")
    ax[1].set_xlabel("distance to the brick [m]")
    ax[1].set_ylabel("error vs truth")
    ax[1].invert_xaxis()
    ax[1].legend(fontsize=8)
    ax[2].plot(t, [r["estimates_per_s"] for r in rows], color="tab:blue", alpha=0.35, label="raw")
    ax[2].plot(t, [r["estimates_per_s_avg3"] for r in rows], color="tab:blue", label="averaged over 3 frames")
    ax[2].axhline(40, color="gray", ls="--", lw=1, label="thesis ~40 est/s")
    ax[2].set_xlabel("time [s]")
    ax[2].set_ylabel("estimates per second (kf)")
    ax[2].legend(fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    common.save_figure(fig, "e2_approach.png", "E2 (thesis Figs. 13-14): camera approaching the brick from 2 m at 0.5 m/s")


if __name__ == "__main__":
    main()
