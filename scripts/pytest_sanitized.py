"""Runs pytest against the AddressSanitizer + UBSan build of brickfit's module (make test-sanitize).

The module built in build/sanitize is copied with the Python package into build/sanitize/pkg,
and this interpreter must have the ASan runtime preloaded (LD_PRELOAD, set by the Makefile)
because the interpreter itself is not instrumented. The editable install's import hook is
taken out first, so that `import brickfit` finds the sanitized copy, not the installed one.

    python scripts/pytest_sanitized.py build/sanitize [pytest arguments]
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    build = Path(sys.argv[1]).resolve()
    modules = sorted(build.glob("_core*.so"))
    if not modules:
        print(f"error: no _core*.so in {build}: build it with -DBRICKFIT_BUILD_PYTHON=ON", file=sys.stderr)
        return 2
    pkg = build / "pkg"
    shutil.rmtree(pkg, ignore_errors=True)
    shutil.copytree(ROOT / "python" / "brickfit", pkg / "brickfit")
    shutil.copy2(modules[0], pkg / "brickfit" / modules[0].name)
    sys.meta_path[:] = [f for f in sys.meta_path if type(f).__name__ != "ScikitBuildRedirectingFinder"]
    sys.path.insert(0, str(pkg))
    import brickfit  # noqa: E402

    if not str(Path(brickfit.__file__).resolve()).startswith(str(pkg)):
        print(f"error: imported {brickfit.__file__}, not the sanitized copy in {pkg}", file=sys.stderr)
        return 2
    import pytest  # noqa: E402

    return int(pytest.main(["-p", "no:cacheprovider", *sys.argv[2:]]))


if __name__ == "__main__":
    sys.exit(main())
