"""Every figure in the README's tables comes from bench/results/ (bench/readme_tables.py)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _tables():
    spec = importlib.util.spec_from_file_location("readme_tables", ROOT / "bench" / "readme_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_tables_are_the_results():
    tables = _tables()
    text = (ROOT / "README.md").read_text()
    blocks = {m.group(2) for m in tables.BLOCK.finditer(text)}
    assert blocks == set(tables.TABLES), f"README.md table blocks {sorted(blocks)}, expected {sorted(tables.TABLES)}"
    assert tables.render_readme(text) == text, (
        "README.md's tables differ from bench/results/: run `python bench/readme_tables.py --write`")
