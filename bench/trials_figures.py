"""Redraws the trial figures (distance.png, thesis Fig. 16; offsets.png, Fig. 17) of every run in
bench/results/trials/ from its records (trials.jsonl.gz), with the package's matplotlib
drawing (brickfit.trials.plots; needs the `.[plots]` extra).

    python bench/trials_figures.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from brickfit.trials.plots import draw_figures  # noqa: E402
from sweep_speed import read_records  # noqa: E402

TRIALS = Path(__file__).resolve().parent / "results" / "trials"


def main() -> None:
    for folder in sorted(p for p in TRIALS.iterdir() if (p / "trials.jsonl.gz").exists()):
        records = list(read_records(folder).values())
        colour = json.loads((folder / "summary.json").read_text())["config"].get("colour", "red")
        written = draw_figures(records, folder, colour)
        print(f"{folder.name}: {len(records)} trials, wrote {', '.join(p.name for p in written) or 'nothing'}")


if __name__ == "__main__":
    main()
