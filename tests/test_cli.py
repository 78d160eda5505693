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


def test_stockpile_tracks_every_brick_and_scores_them(tmp_path):
    out = tmp_path / "pile"
    proc = subprocess.run([sys.executable, "-m", "brickfit", "stockpile", "--frames", "20", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["frames"] == 20 and summary["bricks"] == 14
    assert summary["identity_switches"] == 0 and summary["colour_swaps"] == 0
    assert summary["wrong_valid"] <= 0.05 * summary["valid_poses"]  # stated in the README: not yet 0
    lines = (out / "tracks.jsonl").read_text().splitlines()
    assert len(lines) == 20
    last = json.loads(lines[-1])["tracks"]
    assert len({t["id"] for t in last}) == len(last) >= 10  # the tracks are born, one id each
    assert {t["colour"] for t in last} >= {"red", "green", "blue"}
    assert (out / "overlay.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for duration in ("0", "0.01", "nan", "inf"):
        bad = subprocess.run([sys.executable, "-m", "brickfit", "stockpile", "--duration", duration, "--out", str(out)],
                             capture_output=True, text=True, timeout=60)
        assert bad.returncode == 2 and "duration" in bad.stderr, duration
