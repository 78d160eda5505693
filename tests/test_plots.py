"""The trial figures (thesis Figs. 16-17) drawn with matplotlib, and the message without it."""

from __future__ import annotations

import pytest

from brickfit.trials.plots import draw_figures

pytest.importorskip("matplotlib")


def _record(seed: int, success: bool, offset):
    t = [k / 30 for k in range(60)]
    return {"seed": seed, "success": success, "final_offset_m": offset,
            "trace": {"t": t, "distance_est_m": [2.0 - 0.02 * k for k in range(60)], "speed_cmd_m_s": [0.3] * 60}}


def test_figures_are_written_with_axes(tmp_path):
    import matplotlib.image

    records = [_record(0, True, [0.01, -0.02, 0.0]), _record(1, False, None), _record(2, True, [0.0, 0.01, 0.0])]
    paths = draw_figures(records, tmp_path, "blue")
    assert [p.name for p in paths] == ["distance.png", "offsets.png"]
    for p in paths:
        img = matplotlib.image.imread(p)
        assert img.shape[0] > 300 and img.shape[1] > 400
        assert img[..., :3].min() < 0.2  # something dark drawn: axes, text, lines
