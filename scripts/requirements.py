"""Prints the requirements pyproject.toml lists, so that the Makefile never repeats them.

    python scripts/requirements.py build     # [build-system] requires
    python scripts/requirements.py EXTRA     # [project.optional-dependencies] EXTRA
"""

import sys
import tomllib
from pathlib import Path

PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    data = tomllib.loads(PYPROJECT.read_text())
    if argv[1] == "build":
        reqs = data["build-system"]["requires"]
    else:
        extras = data["project"].get("optional-dependencies", {})
        if argv[1] not in extras:
            print(f"extra: expected one of {sorted(extras)}, got {argv[1]!r}", file=sys.stderr)
            return 2
        reqs = extras[argv[1]]
    print(" ".join(f'"{r}"' for r in reqs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
