"""The README's measured figures, generated from bench/results/ (one source for every figure).

Each table sits in the README between ``<!-- table:NAME -->`` and ``<!-- /table -->``;
``python bench/readme_tables.py`` prints them all, ``--write`` puts them into README.md, and
tests/test_readme.py fails when the README's copy differs from what the results give.

    python bench/readme_tables.py [--write]
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import trials_table  # noqa: E402

RESULTS = HERE / "results"
README = HERE.parent / "README.md"


def load(name: str) -> dict:
    return json.loads((RESULTS / name).read_text())


def mm(v: float) -> str:
    return f"{v * 1e3:.1f} mm"


def measured() -> list[str]:
    rate = {(r["sequence"], r["mode"], r.get("variant", "default")): r for r in load("tracking_rate.json")["results"]}
    e1_all = load("e1_detection.json")
    e1 = e1_all["summary"]["kf"]
    per_yaw = [row["kf"]["thesis_rms_m"] for row in e1_all["yaws"] if row["kf"].get("thesis_rms_m") is not None]
    e2 = load("e2_approach.json")["summary"]
    static, approach = rate[("static_1m", "kf", "default")], rate[("approach_2m_to_0.6m", "kf", "default")]
    static_thesis = rate[("static_1m", "kf", "thesis")]
    thesis_rms = e1.get("mean_thesis_rms_m")

    def variants(sequence: str) -> str:  # the same tracker with one change undone, side by side
        words = {"dense": "every pixel classified", "pcl_icp": "PCL's ICP loop", "hsv": "converting to HSV"}
        got = [f"{rate[(sequence, 'kf', v)]['steady_estimates_per_s']:.0f} {w}" for v, w in words.items()
               if (sequence, "kf", v) in rate]
        return "; ".join(got)
    return [
        "| | thesis | brickfit `kf` |",
        "|---|---|---|",
        f"| estimates per second, static brick 1 m (`Tracker.update` from Python) | ~20 | "
        f"**{static['steady_estimates_per_s']:.0f}** ({static_thesis['steady_estimates_per_s']:.0f} with the thesis's "
        f"registration alone; {variants('static_1m')}) |",
        f"| estimates per second, approach 2 m to 0.6 m | ~40 | **{approach['steady_estimates_per_s']:.0f}** "
        f"({variants('approach_2m_to_0.6m')}) |",
        f"| detection test, 25 yaws: valid | 25/25 | {e1['valid_yaws']}/25 |",
        f"| ... RMS, eq. (12) as the thesis (model to points): mean, median over the yaws | 2.8 mm (mean) | "
        f"{'-' if thesis_rms is None else mm(thesis_rms)}, {mm(float(np.median(per_yaw))) if per_yaw else '-'} |",
        f"| ... mean RMS, points to model within 5 cm (`est.rms`) | - | {mm(e1['mean_rms_m'])} |",
        f"| ... median / worst centre error vs ground truth | not measured | "
        f"{e1['median_centre_error_m'] * 1e3:.2f} / {e1['max_centre_error_m'] * 1e3:.1f} mm |",
        f"| ... median / worst long-axis error vs ground truth | not measured | "
        f"{np.degrees(e1['median_long_axis_error_rad']):.2f} / {np.degrees(e1['max_long_axis_error_rad']):.2f} deg |",
        f"| approach test: valid frames, median centre error | tracked all the way | "
        f"{e2['valid']}/{e2['frames']}, {e2['median_centre_error_m'] * 1e3:.2f} mm |",
    ]


def us_or_dash(v: float | None) -> str:
    return "-" if v is None else f"{v * 1e6:.0f} us"


def sweep() -> list[str]:
    d = load("sweep_speed.json")
    quiet, main, frames = d["sweep_100_quiet"], d.get("sweep_100_main"), d.get("frames_camera")
    line = (f"100 seeded nonstop trials on 2 workers: {quiet['wall_s_before'] / 60:.1f} min with the code before "
            f"(the issue measured 17.7 min), {quiet['wall_s_after'] / 60:.1f} min with the faster camera and the tracker before "
            f"({quiet['ratio']:.2f}x; records identical {quiet['records_identical']}/{quiet['records_compared']} but the "
            f"wall-clock fields)")
    if main:
        line += (f", {main['wall_s_after'] / 60:.1f} min with the faster tracker too ({main['ratio']:.2f}x; "
                 f"{main['successes_after']}/{main['trials']} lifted as before, the records' other fields differ: "
                 f"the estimates changed)")
    lazy = d.get("sweep_100_read_frames")
    if lazy:
        fields = sorted({f for diff in lazy["differences"].values() for f in diff})
        line += (f", {lazy['wall_s_after'] / 60:.1f} min rendering only the frames the strategy reads (none from the "
                 f"grip on; {lazy['wall_s_before'] / lazy['wall_s_after']:.2f}x the run before it; "
                 f"{lazy['successes_after']}/{lazy['trials']} lifted, the records the same but for "
                 f"{', '.join(f'`{f}`' for f in fields) or 'nothing'})")
    if frames:
        line += (f"; the camera's frames of seeds {', '.join(map(str, frames['seeds']))}: "
                 f"{frames['frames_identical']}/{frames['frames_compared']} identical")
    return [line + " (bench/sweep_speed.py, bench/results/sweep_speed.json)."]


def stages() -> list[str]:
    d = load("stage_table.json")
    lines = ["| distance | pixels of the brick | classified | est/s (every pixel) | segmentation | back-projection "
             "| ICP | refinement | filter | total | binding | centre error |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in d["static"]:
        r, dense = row["default"], row["dense"]
        st = r["stage_median_s"]
        us = lambda k: f"{st[k] * 1e6:.0f} us"  # noqa: E731
        lines.append(f"| {row['distance_m']:.1f} m | {r['median_pixels']:.0f} | {r.get('median_classified', 0):.0f} | "
                     f"**{r['estimates_per_s']:.0f}** ({dense['estimates_per_s']:.0f}) | {us('segmentation')} "
                     f"({dense['stage_median_s']['segmentation'] * 1e6:.0f}) | {us('back_projection')} | {us('icp')} | "
                     f"{us('refine')} | {us('filter')} | {us('total')} | "
                     f"{us_or_dash(r.get('median_binding_s'))} | {mm(r['median_centre_error_m'])} |")
    bins = d["approach_bins"]
    lines.append("")
    lines.append("Approach 2.4 m to 0.6 m, estimates per second per 0.2 m (every pixel classified in brackets): " +
                 ", ".join(f"{b['from_m']:.1f}-{b['to_m']:.1f} m **{b['default']['estimates_per_s']:.0f}** "
                           f"({b['dense']['estimates_per_s']:.0f})" for b in bins) +
                 f"; slowest {d['slowest_approach_bin_estimates_per_s']:.0f}.")
    if "cost_0.6m_over_2.0m" in d:
        lines.append("")
        lines.append(f"The update's median cost at 0.6 m is **{d['cost_0.6m_over_2.0m']:.2f}x** that at 2.0 m; the "
                     f"dearest distance costs {d['dearest_over_cheapest']:.2f}x the cheapest.")
    return lines


def roofline() -> list[str]:
    d = load("roofline.json")
    hw = d["hardware"]
    lines = [f"This core, one thread (bench/roofline.py): streaming {hw['stream_bandwidth_B_per_s'] / 1e9:.1f} GB/s, "
             f"independent random cache-line fetches {hw['random_line_fetch_s'] * 1e9:.1f} ns each, float32 "
             f"matrix products {hw['float32_gemm_flop_per_s'] / 1e9:.0f} GFLOP/s.", "",
             "| brick at | pixels classified | points | ICP iterations, refinement steps | operations | bytes needed "
             "(cache lines) | floor: line fetches / operations | measured | from the floor |",
             "|---|---|---|---|---|---|---|---|---|"]
    for e in d["estimates"]:
        lines.append(f"| {e['distance_m']:.1f} m | {e['classified']:.0f} (step {e['grid_step_px']} px) | "
                     f"{e['points']:.0f} | {e['icp_iterations']:.0f}, {e['refine_steps']:.0f} | "
                     f"{e['operations'] / 1e6:.2f} M | {e['useful_bytes'] / 1e3:.0f} kB ({e['cache_lines']:.0f}) | "
                     f"{e['floor_line_fetches_s'] * 1e6:.0f} / {e['floor_operations_s'] * 1e6:.1f} us | "
                     f"{e['median_wall_s'] * 1e6:.0f} us | {e['from_the_floor']:.1f}x |")
    return lines


def sway() -> list[str]:
    d = load("sway_approach.json")
    lines = ["| configuration | worst run: frames good | p95 centre error | max centre error | max error along the length |",
             "|---|---|---|---|---|"]
    for name, s in d["summary"].items():
        if name == "targets":
            continue
        lines.append(f"| {name} | {s['worst_run_good_share']:.1%} | {mm(s['p95_centre_error_m'])} | "
                     f"{mm(s['max_centre_error_m'])} | {mm(s['max_error_along_length_m'])} |")
    return lines


def peers() -> list[str]:
    d = load("peers.json")
    lines = ["| sequence | measurement | method | ms per frame | time / brickfit | p95 centre error | max along the length |",
             "|---|---|---|---|---|---|---|"]
    for part, label in (("registration_alone", "registration alone"), ("whole_tracker", "whole tracker")):
        for seq, rows in d.get(part, {}).items():
            for name, r in rows.items():
                lines.append(f"| {seq} | {label} | {name} | {r['median_wall_s'] * 1e3:.2f} | {r['ratio_to_brickfit']:.2f} | "
                             f"{mm(r['p95_centre_error_m'])} | {mm(r['max_along_length_m'])} |")
    return lines


def visp() -> list[str]:
    d = load("visp_peer.json")
    lines = ["| protocol | method | valid / frames | p95 centre error | ms per frame (with its input built) | time / brickfit |",
             "|---|---|---|---|---|---|"]
    for protocol, p in d["protocols"].items():
        for name, m in p["methods"].items():
            s = m["summary"]
            lines.append(f"| {protocol} | {name} | {s['valid']}/{s['frames']} | {mm(s['p95_centre_error_m'])} | "
                         f"{s['median_ms']:.2f} ({s['median_ms_with_input']:.2f}) | "
                         f"{s['ratio_to_brickfit']:.1f} ({s['ratio_to_brickfit_with_input']:.1f}) |")
    return lines


def threads() -> list[str]:
    d = load("thread_scaling.json")
    lines = ["| threads (one kf tracker each) | estimates per second, all threads | vs one thread | poses bit-identical to one thread |",
             "|---|---|---|---|"]
    for r in d["rows"].values():
        lines.append(f"| {r['threads']} | {r['estimates_per_s']:.0f} | {r['speedup_vs_1']:.2f}x | "
                     f"{'yes' if d['bit_identical'] else 'NO'} |")
    return lines


def faults() -> list[str]:
    d = load("faults.json")
    lines = ["| fault | default: frames good | valid poses > 3 cm off | thesis's thresholds: good | thesis's method: good |",
             "|---|---|---|---|---|"]
    for part in ("per_frame", "sequence"):
        for name, r in d[part].items():
            rec = r["default"].get("recovery_frames")
            extra = "" if rec is None else f" (back after {rec} frames)"
            lines.append(f"| {name} | {r['default']['good_share']:.1%}{extra} | {r['default']['confidently_wrong']} | "
                         f"{r['thesis_thresholds']['good_share']:.1%} | {r['thesis']['good_share']:.1%} |")
    return lines


def multi() -> list[str]:
    d = load("multi_tracking.json")
    lines = ["| sequence | frames | half-visible (brick, frame) | tracked within 10 mm, 3 deg | valid poses | "
             "valid > 3 cm off | worst valid | identity switches | ghosts | frames/s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for kind in ("stockpile", "approach", "occlusion", "occlusion_by_bricks"):
        for seed, r in d.get(kind, {}).items():
            lines.append(f"| {kind.replace('_', ' ')} seed {seed} | {r['frames']} | {r['half_visible']} | {r['good_share']:.1%} | "
                         f"{r['valid_poses']} | {r['wrong_valid']} | {100 * r['worst_valid_error_m']:.1f} cm | "
                         f"{r['identity_switches']} | {r['ghosts']} | {r['frames_per_s']:.0f} |")
    t, lab = d["totals"], d["labelling"]["median_s"]
    occ = [r["hidden_then"] for kind in ("occlusion", "occlusion_by_bricks") for r in d.get(kind, {}).values()]
    st = [r["stage_median_s"] for r in d["stockpile"].values()]
    stages = ", ".join(f"{k} {1e3 * sum(s[k] for s in st) / len(st):.1f} ms" for k in st[0])
    lines += ["", f"Stockpiles together: {t['stockpile_good']}/{t['stockpile_half_visible']} "
              f"({t['stockpile_good_share']:.1%}) tracked within 10 mm and 3 deg, {t['stockpile_wrong_valid']} of "
              f"{t['stockpile_valid_poses']} valid poses more than 3 cm off, "
              f"{sum(r['identity_switches'] for r in d['stockpile'].values())} identity switches, "
              f"{t['colour_swaps']} colour swaps, {t['stockpile_median_frames_per_s']:.0f} frames/s "
              f"(stages, median: {stages}). Hidden for a second: back with its identity "
              + ", ".join(f"{-o['frames_late']} frames before" if o["frames_late"] is not None and o["frames_late"] < 0
                          else f"{o['frames_late']} frames after" for o in occ)
              + f" being half visible again. One pass for all four colours: {1e3 * lab['one_pass_step2']:.2f} ms "
              f"on a 2-pixel grid ({1e3 * lab['one_pass_step1']:.2f} ms every pixel) against "
              f"{1e3 * lab['per_colour_dense_x4']:.2f} ms for today's segmentation of the whole frame per colour "
              f"({d['labelling']['speedup_vs_dense_x4']:.1f}x; {1e3 * lab['per_colour_budget_x4']:.2f} ms with the "
              f"tracker's fixed budget, which finds only each colour's largest component)."]
    return lines


def recording() -> list[str]:
    d = load("recording_speed.json")
    lines = ["| mode | frames/s, whole pipeline | read | decode | track | write | read + decode | poses vs in-memory |",
             "|---|---|---|---|---|---|---|---|"]
    for mode, r in d["modes"].items():
        st, same = r["stages_ms"], r["versus_in_memory"]
        lines.append(f"| `{mode}` | {r['frames_per_s']:.0f} | {st['read']:.2f} ms | {st['decode']:.2f} ms | "
                     f"{st['track']:.2f} ms | {st['write']:.2f} ms | {r['decode_share']:.0%} | "
                     f"{same['poses_compared']} poses, max {same['max_translation_difference_m']:.1e} m |")
    lines += ["", f"{d['frames']} frames, {d['resolution']}, {d['recording']} ({d['recording_bytes'] / 1e6:.0f} MB), "
              f"bricks {', '.join(d['colours'])}; median of the runs (bench/recording_speed.py)."]
    return lines


def ray() -> list[str]:
    d = load("ray_scaling.json")
    lines = ["| backend | workers | wall time | lifted | records identical to Ray, 1 worker |", "|---|---|---|---|---|"]
    for name, r in d["runs"].items():
        lines.append(f"| {r['backend']} | {r['workers']} | {r['wall_s']:.0f} s | {r['successes']}/{d['n']} | "
                     f"{d['records_identical'][name]}/{d['n']} |")
    lines += ["", f"{d['n']} trials (seeds {d['first_seed']}-{d['first_seed'] + d['n'] - 1}), {d['resolution']}: Ray "
              f"from 1 to 2 workers {d['speedup_ray_1_to_2']:.2f}x faster; Ray with 2 workers takes "
              f"{d['ray_2_vs_local_2']:.2f}x the local pool's time (bench/results/ray_scaling.json)."]
    return lines


def allocations() -> list[str]:
    a = load("allocations.json")["per_call"]
    return [f"Heap allocations per `kf` update in steady state (bench/allocations.py): brickfit's own code "
            f"{a['kf_update_brickfit']:.0f}, PCL's registration {a['kf_update_pcl']:.0f}, OpenCV's internals "
            f"{a['kf_update_opencv']:.0f}, Eigen's (the Umeyama SVD's temporaries in the fused ICP) "
            f"{a.get('kf_update_eigen', 0):.1f}; PCL's own ICP loop alone {a['icp_align_pcl']:.0f}, the fused loop "
            f"{a.get('icp_align_fused', 0):.0f}; alone, back-projection {a['back_project']:.0f}, model generation "
            f"{a['generate_model']:.0f}, the refinement {a['refine_pose']:.0f}."]


def fuzz() -> list[str]:
    d = load("fuzz.json")
    return [f"{d['inputs']:,} inputs in {d['seconds']} s, {len(d['findings'])} findings "
            f"({d['coverage_edges']} coverage edges) in the committed run (bench/results/fuzz.json)."]


def bench_time() -> list[str]:
    d = load("run_all.json")
    return [f"`make bench`'s Python part took {d['total_s'] / 60:.1f} minutes here (bench/results/run_all.json)."]


TABLES = {"bench_time": bench_time, "measured": measured, "stages": stages, "sweep": sweep, "roofline": roofline, "sway": sway, "peers": peers, "visp": visp, "threads": threads, "faults": faults, "allocations": allocations, "multi": multi, "recording": recording, "ray": ray, "fuzz": fuzz, "trials": trials_table.table}
BLOCK = re.compile(r"(<!-- table:(\w+) -->\n)(.*?)(<!-- /table -->)", re.S)


def render_readme(text: str) -> str:
    """The README with every table block regenerated."""
    def sub(m: re.Match) -> str:
        name = m.group(2)
        if name not in TABLES:
            raise KeyError(f"README.md: unknown table {name!r}; known: {sorted(TABLES)}")
        return m.group(1) + "\n".join(TABLES[name]()) + "\n" + m.group(4)
    return BLOCK.sub(sub, text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", action="store_true", help="update README.md in place")
    args = ap.parse_args()
    if args.write:
        README.write_text(render_readme(README.read_text()))
        print(f"wrote {README}")
        return
    for name, fn in TABLES.items():
        print(f"<!-- table:{name} -->\n" + "\n".join(fn()) + "\n<!-- /table -->\n")


if __name__ == "__main__":
    main()
