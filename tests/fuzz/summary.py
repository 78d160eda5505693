"""Writes what a `make fuzz` run did (from libFuzzer's log) as JSON: inputs run, seconds,
findings left in the findings folder, the coverage reached.

    python tests/fuzz/summary.py build/fuzz.log build/fuzz-findings bench/results/fuzz.json
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path


def main(log: str, findings: str, out: str) -> int:
    text = Path(log).read_text(errors="replace")
    done = re.findall(r"Done (\d+) (?:runs )?in (\d+) second", text)
    cov = re.findall(r"cov: (\d+) ft: (\d+)", text)
    found = sorted(p.name for p in Path(findings).glob("*") if p.is_file())
    summary = {
        "harness": "tests/fuzz/fuzz_api.py (atheris over the public Python API)",
        "inputs": int(done[-1][0]) if done else None, "seconds": int(done[-1][1]) if done else None,
        "completed": bool(done), "findings": found,
        "coverage_edges": int(cov[-1][0]) if cov else None, "coverage_features": int(cov[-1][1]) if cov else None,
    }
    Path(out).write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary))
    return 0 if done and not found else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
