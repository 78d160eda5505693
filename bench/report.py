"""Collects bench/results/*.json into bench/results/REPORT.md, with the figures.

    python bench/report.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

R = common.RESULTS


def load(name: str) -> dict | None:
    p = R / name
    return json.loads(p.read_text()) if p.exists() else None


def mm(v) -> str:
    return "-" if v is None else f"{v * 1e3:.2f}"


def deg(v) -> str:
    return "-" if v is None else f"{np.degrees(v):.2f}"


def section_machine(lines: list[str]) -> None:
    meta = common.metadata()
    lines += ["## Machine and versions", "", "| | |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in meta.items()]
    lines.append("")


def section_cpp(lines: list[str]) -> None:
    d = load("cpp_microbench.json")
    lines += ["## C++ microbenchmarks (Google Benchmark, one thread)", ""]
    if d is None:
        lines += ["Not run: `make bench-cpp` writes `cpp_microbench.json`.", ""]
        return
    lines += ["| benchmark | variant | median time | per second | notes |", "|---|---|---|---|---|"]
    for b in d["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
        t_us = b["real_time"] * scale
        notes = ", ".join(f"{k} {b[k]:.0f}" for k in ("icp_iterations", "iterations", "points", "outline_pixels", "pixels", "model_points", "invalid") if k in b)
        lines.append(f"| {b['run_name']} | {b.get('label', '')} | {t_us:.1f} us | {1e6 / t_us:.0f} | {notes} |")
    ctx = d.get("context", {})
    lines += ["", f"Run on {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, {ctx.get('date')}. "
              "The tracked region is the brick's box grown by 30 % + 12 px.", ""]


def section_rate(lines: list[str]) -> None:
    d = load("tracking_rate.json")
    lines += ["## Estimates per second (Python `Tracker.update`, 640x480, one thread)", ""]
    if d is None:
        lines += ["Not run.", ""]
        return
    lines += ["| sequence | mode | registration | steady est/s | all frames est/s | valid | segmentation ms | model ms | ICP ms | refine ms | filter ms | ICP iterations | median centre error mm |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in d["results"]:
        st = r["stage_median_s"]
        variant = {"thesis": "thesis's ICP alone", "hsv": "ICP + refinement, colours by HSV conversion"}.get(
            r.get("variant", "default"), "ICP + refinement")
        lines.append(f"| {r['sequence']} | {r['mode']} | {variant} | {r['steady_estimates_per_s']:.0f} | {r['estimates_per_s']:.0f} | "
                     f"{r['valid']}/{r['frames']} | {st['segmentation'] * 1e3:.2f} | {st['model'] * 1e3:.3f} | "
                     f"{st['icp'] * 1e3:.2f} | {st.get('refine', 0.0) * 1e3:.2f} | {st['filter'] * 1e3:.3f} | {r['median_icp_iterations']:.0f} | "
                     f"{mm(r['median_centre_error_m'])} |")
    lines += ["", "The thesis: about 20 estimates/s static and 40 approaching (MATLAB, offline).", ""]


def section_e1(lines: list[str]) -> None:
    d = load("e1_detection.json")
    lines += ["## E1: the thesis's Figure 12 with ground truth", ""]
    if d is None:
        lines += ["Not run.", ""]
        return
    lines += ["Red brick 1 m from a camera 0.70 m high, 25 yaws from -90 to 90 degrees, Kinect-like noise.",
              "RMS both ways: brickfit's (each sub-sampled point to the model, within 5 cm) and the thesis's eq. (12) "
              "(each model point to the closest of all the component's points; the thesis's mean: 2.8 mm).",
              "", "| method | valid yaws | median centre mm | max centre mm | median axis deg | max axis deg | mean RMS mm | mean thesis-direction RMS mm | median est/s |",
              "|---|---|---|---|---|---|---|---|---|"]
    for mode, s in d["summary"].items():
        thesis_rms = s.get("mean_thesis_rms_m")
        lines.append(f"| {mode} | {s['valid_yaws']}/25 | {mm(s['median_centre_error_m'])} | {mm(s['max_centre_error_m'])} | "
                     f"{deg(s['median_long_axis_error_rad'])} | {deg(s['max_long_axis_error_rad'])} | "
                     f"{s['mean_rms_m'] * 1e3:.2f} | {mm(thesis_rms)} | {s['median_estimates_per_s']:.0f} |")
    lines += ["", "![E1](e1_detection.png)", "", "<details><summary>Per yaw</summary>", "",
              "| yaw deg | single valid / c mm / a deg | init valid / c mm / a deg | kf valid / c mm / a deg |", "|---|---|---|---|"]
    for row in d["yaws"]:
        cells = [f"{row[m]['valid']} / {mm(row[m]['centre_error_m'])} / {deg(row[m]['long_axis_error_rad'])}"
                 for m in ("single", "init", "kf")]
        lines.append(f"| {row['yaw_deg']:.1f} | " + " | ".join(cells) + " |")
    lines += ["", "</details>", ""]


def section_e2(lines: list[str]) -> None:
    d = load("e2_approach.json")
    lines += ["## E2: the approach, the thesis's Figures 13-14", ""]
    if d is None:
        lines += ["Not run.", ""]
        return
    s = d["summary"]
    lines += [f"Camera approaching from 2.0 m to 0.6 m at {s['speed_m_s']} m/s, kf: {s['valid']}/{s['frames']} frames valid, "
              f"{s['reinitialisations']} initialisation(s), median centre error {mm(s['median_centre_error_m'])} mm "
              f"(90th percentile {mm(s['p90_centre_error_m'])}), median long-axis error {deg(s['median_long_axis_error_rad'])} deg, "
              f"{s['estimates_per_s']:.0f} estimates/s (thesis: about 40).", "", "![E2](e2_approach.png)", ""]


def section_e3(lines: list[str]) -> None:
    d = load("e3_bricks_and_distances.json")
    lines += ["## E3: the four bricks at 1, 2 and 3 m", ""]
    if d is None:
        lines += ["Not run.", ""]
        return
    lines += ["kf over 5 static frames (last frame) and init (first frame); camera 0.70 m high; "
              "'corners in view' is the share of the brick's 8 corners inside the image.", "",
              "| colour | distance m | yaw deg | corners in view | kf valid frames | kf centre mm | kf axis deg | kf RMS mm | init valid | init centre mm |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in d["rows"]:
        k, i = r["kf"], r["init"]
        lines.append(f"| {r['colour']} | {r['distance_m']:.0f} | {r['yaw_deg']:.0f} | {r['corners_in_view']:.2f} | "
                     f"{k['valid_frames']}/5 {'' if k['valid'] else '(' + k['status'] + ')'} | "
                     f"{mm(k['centre_error_m'])} | {deg(k['long_axis_error_rad'])} | {k['rms_m'] * 1e3:.1f} | "
                     f"{i['valid']} | {mm(i['centre_error_m'])} |")
    lines.append("")


def section_sway(lines: list[str]) -> None:
    d = load("sway_approach.json")
    lines += ["## The swaying approach (beyond the thesis)", ""]
    if d is None:
        lines += ["Not run: `python bench/sway_approach.py`.", ""]
        return
    runs = d["runs"]
    lines += [f"{len(runs)} runs ({', '.join(sorted({r['colour'] for r in runs}))}; yaws -90..90 deg; seeds "
              f"{min(r['seed'] for r in runs)}-{max(r['seed'] for r in runs)}), 640x480 at 30 frames/s: the camera "
              "approaches at 0.4 m/s swaying +-8 cm at 0.7 Hz, rolling and pitching up to +-2.5 deg, aiming at the "
              "brick; every configuration on the same frames. 'good': valid and within 10 mm and 3 deg of the truth, "
              "as a share of the frames where the brick is wholly in view.", "",
              "| configuration | worst run's good share | worst run's valid share | median centre mm | p95 centre mm | max centre mm | max error along the length mm | median est/s |",
              "|---|---|---|---|---|---|---|---|"]
    for name, s in d["summary"].items():
        if name == "targets":
            continue
        lines.append(f"| {name} | {s['worst_run_good_share']:.1%} | {s['worst_run_valid_share']:.1%} | "
                     f"{mm(s['median_centre_error_m'])} | {mm(s['p95_centre_error_m'])} | {mm(s['max_centre_error_m'])} | "
                     f"{mm(s['max_error_along_length_m'])} | {1.0 / s['median_wall_s']:.0f} |")
    lines += ["", "Targets (refined_world): " + ", ".join(f"{k} {'yes' if v else 'NO'}" for k, v in d["summary"]["targets"].items()),
              "", "![sway](sway_approach.png)", ""]


def section_peers(lines: list[str]) -> None:
    d = load("peers.json")
    lines += ["## Peers on the same frames, in the same run, like for like", ""]
    if d is None or "registration_alone" not in d:
        lines += ["Not run: `python bench/peers.py`.", ""]
        return
    lines += ["**(a) Registration alone**: the same points (brickfit's segmentation, 500-point sub-sample), the same "
              "guess (the truth moved 2 cm and turned 5 deg, seeded), the same model; only the registration timed. "
              "brickfit's refinement also uses the colour outline, which the point-only peers cannot.",
              "**(b) The whole tracker**: the same initialisation (brickfit's init on the first frame) and the same "
              "region rule (the last estimate's box grown by 30 % + 12 px) for every method; the peers segment it "
              "with pip's cv2 and register from their last estimate; brickfit kf runs as it is. First frame excluded. "
              "One thread, 640x480.", ""]
    for part in ("registration_alone", "whole_tracker"):
        for seq, rows in d[part].items():
            lines += [f"**{part.replace('_', ' ')}: {seq}**", "",
                      "| method | ms | est/s | time / brickfit | median centre mm | p95 centre mm | max centre mm | max along length mm | median axis deg |",
                      "|---|---|---|---|---|---|---|---|---|"]
            for name, r in rows.items():
                lines.append(f"| {name} | {r['median_wall_s'] * 1e3:.3f} | {r['estimates_per_s']:.0f} | {r['ratio_to_brickfit']:.2f} | "
                             f"{mm(r['median_centre_error_m'])} | {mm(r['p95_centre_error_m'])} | {mm(r['max_centre_error_m'])} | "
                             f"{mm(r['max_along_length_m'])} | {deg(r['median_long_axis_error_rad'])} |")
            lines.append("")
    v = load("visp_peer.json")
    lines += ["## ViSP's model-based tracker, side by side (C++)", ""]
    if v is None:
        lines += ["Not run: `make bench-visp` (needs Debian's libvisp-dev).", ""]
        return
    meta = v["meta"]
    lines += [f"`bench/cpp/visp_peer.cpp` (ViSP {meta['visp_version']}, `vpMbGenericTracker`, one thread), brickfit's "
              "ray-cast frames, 640x480: the static protocol (25 yaws x 10 frames at 1 m) and a swaying approach (7 yaws, "
              "2.4 m to 0.9 m). " + meta["note"], "",
              "| protocol | method | valid / frames | median centre mm | p95 centre mm | max centre mm | median ms | ms with its input built | time / brickfit (with input) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for protocol, p in v["protocols"].items():
        for name, m in p["methods"].items():
            s = m["summary"]
            lines.append(f"| {protocol} | {name} | {s['valid']}/{s['frames']} | {mm(s['median_centre_error_m'])} | "
                         f"{mm(s['p95_centre_error_m'])} | {mm(s['max_centre_error_m'])} | {s['median_ms']:.2f} | "
                         f"{s['median_ms_with_input']:.2f} | {s['ratio_to_brickfit']:.2f} ({s['ratio_to_brickfit_with_input']:.2f}) |")
    lines.append("")


def section_robustness(lines: list[str]) -> None:
    """The hardening benchmarks: faults (bench/faults.py), threads (bench/thread_scaling.py),
    allocations (bench/allocations.py), the fuzzer (make fuzz); the README prints the same."""
    f = load("faults.json")
    lines += ["## Faults (`python bench/faults.py`)", ""]
    if f is None:
        lines += ["Not run.", ""]
    else:
        lines += [f"{f['setup']['sequence']}, {f['setup']['resolution']}, fault seed {f['setup']['fault_seed']}; "
                  f"good: {f['setup']['good']}; wrong: {f['setup']['wrong']}. Models: docs/faults.md.", "",
                  "| fault | configuration | valid | good | max valid error | valid > 3 cm | recovery frames |",
                  "|---|---|---|---|---|---|---|"]
        for part in ("per_frame", "sequence"):
            for name, per in f[part].items():
                for config, r in per.items():
                    lines.append(f"| {name} | {config} | {r['valid_share']:.1%} | {r['good_share']:.1%} | "
                                 f"{mm(r['max_valid_error_m'])} | {r['confidently_wrong']} | {r.get('recovery_frames', '-')} |")
        lines += ["", f"Targets: {f['targets']}", ""]
    t = load("thread_scaling.json")
    if t is not None:
        lines += ["## Threads (`python bench/thread_scaling.py`)", "", "| threads | estimates/s (all) | vs one |", "|---|---|---|"]
        lines += [f"| {r['threads']} | {r['estimates_per_s']:.0f} | {r['speedup_vs_1']:.2f} |" for r in t["rows"].values()]
        lines += ["", f"Bit-identical to one thread: {t['bit_identical']}.", ""]
    a = load("allocations.json")
    if a is not None:
        lines += ["## Heap allocations per call in steady state (`python bench/allocations.py`)", "",
                  "| call | allocations |", "|---|---|"]
        lines += [f"| {k} | {v:.2f} |" for k, v in a["per_call"].items()]
        lines += ["", a["attribution"], ""]
    z = load("fuzz.json")
    if z is not None:
        lines += ["## Fuzzing (`make fuzz`)", "",
                  f"{z['inputs']:,} inputs in {z['seconds']} s, findings: {z['findings'] or 'none'}, "
                  f"{z['coverage_edges']} coverage edges ({z['harness']}).", ""]


def main() -> None:
    lines = ["# brickfit benchmark report", "",
             "Regenerate with `make bench` (C++ microbenchmarks, then `bench/run_all.py`). Timings are medians on "
             "the machine below; ratios measured side by side in one run mean more than absolute times.", ""]
    for section in (section_machine, section_cpp, section_rate, section_e1, section_e2, section_e3, section_sway,
                    section_peers, section_robustness):
        section(lines)
    out = R / "REPORT.md"
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
