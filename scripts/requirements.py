"""Prints the requirements pyproject.toml lists, so that the Makefile never repeats them.

    python scripts/requirements.py build     # [build-system] requires
    python scripts/requirements.py EXTRA     # [project.optional-dependencies] EXTRA
"""

import shlex
import sys
from pathlib import Path

try:
    import tomllib  # Python 3.11+
except ModuleNotFoundError:  # pragma: no cover
    sys.exit("scripts/requirements.py: needs Python 3.11 or newer (tomllib) to read pyproject.toml")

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
    if not reqs:
        print(f"{argv[1]}: no requirements listed in pyproject.toml", file=sys.stderr)
        return 2
    print(" ".join(shlex.quote(r) for r in reqs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
