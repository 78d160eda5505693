"""Prints the README's grasp-trial table from the runs' summaries in bench/results/trials/.

    python bench/trials_table.py
"""

from __future__ import annotations

import json
from pathlib import Path

TRIALS = Path(__file__).resolve().parent / "results" / "trials"
ROWS = [("improved (`nonstop`)", "nonstop_200_drift0"),
        ("improved (`nonstop`)", "nonstop_200_drift0.02"),
        ("improved (`nonstop`), the code of 2026-12-14", "nonstop_50_drift0.02_final"),
        ("improved (`nonstop`)", "nonstop_60_drift0.05"),
        ("thesis (`paper`)", "paper_30_drift0.02"),
        ("improved (`nonstop`), refined tracker", "nonstop_60_drift0.02_refined"),
        ("improved (`nonstop`), painted-foam camera (`--appearance painted`)", "nonstop_30_drift0.02_painted"),
        ("improved (`nonstop`), the tracker of 2026-12-16 (the same cost at every distance, 320 points)",
         "nonstop_100_drift0.02_session8"),
        ("improved (`nonstop`), stockpile, target red (`--scene stockpile --target red`)", "stockpile_red_100"),
        ("improved (`nonstop`), stockpile, target green", "stockpile_green_100"),
        ("improved (`nonstop`), stockpile, target green, held-out seeds", "stockpile_green_100_heldout")]


def fmt(v, scale: float = 1.0, spec: str = "{:.2f}") -> str:
    return "-" if v is None else spec.format(v * scale)


def table() -> list[str]:
    """The table's lines (markdown)."""
    lines = ["| strategy | odometry drift | trials (seeds) | lifted | time to lift, median / p90 | time to attach, median "
             "| offset from the plate's centre, median | retried | wall time |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, folder in ROWS:
        path = TRIALS / folder / "summary.json"
        if not path.exists():
            continue
        s = json.loads(path.read_text())
        drift = f"{s['config']['odometry_drift']:g}"
        lines.append(f"| {name} | {drift} m/m | {s['n']} ({s['first_seed']}-{s['last_seed']}) | {s['successes']} | "
                     f"{fmt(s['median_time_to_lift_s'])} / {fmt(s['p90_time_to_lift_s'])} s | "
                     f"{fmt(s['median_time_to_attach_s'])} s | {fmt(s['median_offset_m'], 100, '{:.1f}')} cm | "
                     f"{s['trials_with_retries']} | {s['wall_s'] / 60:.0f} min |")
    for name, folder in ROWS:
        path = TRIALS / folder / "summary.json"
        s = json.loads(path.read_text()) if path.exists() else {}
        if "stockpile" not in s:
            continue
        p = s["stockpile"]
        lines += ["", f"Stockpile, target {s['config']['colour']}, seeds {s['first_seed']}-{s['last_seed']} "
                      f"(bench/results/trials/{folder}): the magnet took a brick "
                      f"of the target's colour in {p['picked_target_colour']} of {s['n']} trials, one of "
                      f"another colour in {p['picked_other_colour']}, dropped one in {p.get('dropped', 0)}; the brick it "
                      f"named (its estimate's nearest when the descent began) in {p.get('picked_named', '-')}; the "
                      f"brick the rule intends from the start (top layer, nearest; by the truth) in "
                      f"{p['picked_intended']}; neighbours moved more than 2 cm in "
                      f"{p['trials_with_neighbours_moved']} trials (the furthest any moved: "
                      f"{fmt(p['max_neighbour_moved_m'], 100, '{:.1f}')} cm)."]
    return lines


def main() -> None:
    print("\n".join(table()))


if __name__ == "__main__":
    main()
