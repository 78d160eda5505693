"""The optional extras (matplotlib `.[plots]`, rerun-sdk `.[rerun]`, ray `.[cluster]`, rosbags
`.[bags]`) made missing: each feature says what to install instead of failing obscurely. These
tests hide the package from the import system, so they run whether it is installed or not."""

from __future__ import annotations

import sys

import pytest

from brickfit.cli import main


def test_without_matplotlib_no_figures_and_a_message(tmp_path, monkeypatch, capsys):
    from brickfit.trials.plots import PLOTS_MISSING, draw_figures

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib raises ImportError
    record = {"seed": 0, "success": True, "final_offset_m": [0.0, 0.0, 0.0],
              "trace": {"t": [0.0, 0.1], "distance_est_m": [2.0, 1.9], "speed_cmd_m_s": [0.3, 0.3]}}
    assert draw_figures([record], tmp_path) == []
    assert PLOTS_MISSING in capsys.readouterr().err and "brickfit[plots]" in PLOTS_MISSING
    assert not (tmp_path / "distance.png").exists()


def test_without_rerun_the_views_say_what_to_install(tmp_path, monkeypatch, capsys):
    from brickfit.viewer import RerunView

    with pytest.raises(ValueError, match="spawn=True or a save path"):
        RerunView()
    monkeypatch.setitem(sys.modules, "rerun", None)
    with pytest.raises(ImportError, match=r"brickfit\[rerun\]"):
        RerunView(save=tmp_path / "x.rrd")
    for argv in (["demo", "--frames", "1", "--out", str(tmp_path / "d"), "--rerun-save", str(tmp_path / "d.rrd")],
                 ["trials", "--n", "1", "--rerun-save", str(tmp_path / "t.rrd")]):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2 and "brickfit[rerun]" in capsys.readouterr().err
    assert not (tmp_path / "d.rrd").exists()


def test_without_ray_the_backend_says_what_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(SystemExit) as e:
        main(["trials", "--n", "1", "--backend", "ray"])
    assert e.value.code == 2 and "brickfit[cluster]" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["trials", "--n", "1", "--ray-address", "auto"])
    assert "only with --backend ray" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["trials", "--n", "1", "--backend", "ray", "--ray-address", "auto", "--rerun"])
    assert "--rerun with --ray-address" in capsys.readouterr().err


def test_without_rosbags_a_bag_says_what_to_install(tmp_path, monkeypatch):
    from brickfit.recordings import RecordingError, open_recording

    (tmp_path / "x.bag").write_bytes(b"#ROSBAG V2.0\n")
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)
    with pytest.raises(RecordingError, match=r"brickfit\[bags\]"):
        open_recording(tmp_path / "x.bag")
