"""The console command's demo, end to end."""

import json
import subprocess
import sys


def test_demo_writes_a_picture_and_a_log(tmp_path):
    out = tmp_path / "demo"
    proc = subprocess.run([sys.executable, "-m", "brickfit", "demo", "--frames", "8", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "valid 8/8 frames" in proc.stdout
    png = (out / "overlay.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    log = json.loads((out / "track.json").read_text())
    assert log["summary"]["frames"] == 8 and log["summary"]["valid"] == 8
    assert log["summary"]["median_centre_error_m"] < 0.005
    assert len(log["frames"]) == 8


def test_unknown_command_fails_cleanly():
    proc = subprocess.run([sys.executable, "-m", "brickfit", "fly"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "invalid choice" in proc.stderr
