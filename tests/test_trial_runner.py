"""The trial runner loses nothing: a trial that raises, hangs or kills its process is a
failed record with its reason and the others are kept; trials.jsonl is appended line by line;
--resume continues a partial run; Ctrl-C writes the summary of what finished; a seed run alone
reproduces its record from a sweep."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from brickfit.cli import main as cli_main
from brickfit.trials import TrialConfig, TrialPool, resume_trials, run_trials

import failing_trials

TESTS = Path(__file__).parent


def lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in (path / "trials.jsonl").read_text().splitlines()]


def test_a_raising_a_hanging_and_a_dying_trial_are_recorded_and_the_others_kept(tmp_path):
    t0 = time.monotonic()
    summary = run_trials(6, "nonstop", seed=0, out=str(tmp_path), workers=2, progress=False, time_limit_s=4.0,
                         trial=failing_trials.faulty_trial)
    assert time.monotonic() - t0 < 30, "the hanging trial was not killed at its limit"
    assert summary["n"] == 6 and summary["successes"] == 3 and not summary["interrupted"]
    assert summary["errors"] == {"raised": [1], "timeout": [2], "died": [3]}
    records = {r["seed"]: r for r in lines(tmp_path)}
    assert sorted(records) == [0, 1, 2, 3, 4, 5]
    assert records[1]["reason"] == "ValueError: seed 1 raises on purpose"
    assert "failing_trials.py" in records[1]["error"]["detail"]  # the traceback
    assert records[2]["reason"].startswith("hung: killed after 4 s")
    assert records[3]["reason"] == "the trial's process killed by SIGSEGV"
    assert all(not records[s]["success"] and records[s]["final_stage"] == records[s]["error"]["kind"] for s in (1, 2, 3))
    assert json.loads((tmp_path / "summary.json").read_text())["failures"]["3"]["final_stage"] == "died"


def test_resume_runs_only_the_missing_trials_and_drops_a_line_cut_short(tmp_path):
    run_trials(4, "paper", seed=10, out=str(tmp_path), progress=False, trial=failing_trials.quick_record)
    first = lines(tmp_path)
    text = (tmp_path / "trials.jsonl").read_text().splitlines(keepends=True)
    (tmp_path / "trials.jsonl").write_text("".join(text[:2]) + text[2][: len(text[2]) // 2])  # killed mid-line
    summary = resume_trials(str(tmp_path), progress=False, trial=failing_trials.quick_record)
    after = lines(tmp_path)
    assert summary["n"] == 4 and summary["successes"] == 4 and summary["strategy"] == "paper"
    assert sorted(r["seed"] for r in after) == [10, 11, 12, 13]
    assert after[:2] == first[:2]  # kept as they were, not run again (same random token)
    assert {r["token"] for r in after[2:]}.isdisjoint(r["token"] for r in first)
    with pytest.raises(ValueError, match="resume: expected a folder written by brickfit trials"):
        resume_trials(str(tmp_path / "nowhere"))


def test_ctrl_c_writes_the_summary_of_what_finished_and_resume_completes_it(tmp_path):
    script = (f"import sys; sys.path.insert(0, {str(TESTS)!r}); import failing_trials; "
              f"from brickfit.trials import run_trials; "
              f"s = run_trials(5, 'nonstop', seed=0, out={str(tmp_path)!r}, progress=False, "
              f"trial=failing_trials.hangs_from_seed_2); sys.exit(130 if s['interrupted'] else 0)")
    marker = tmp_path / "seed_2_running"

    def default_signals() -> None:  # the child as a shell starts it, whatever this process did to its own
        signal.pthread_sigmask(signal.SIG_SETMASK, [])
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    # its output to files, not pipes: the fork server it starts may outlive it, holding them open
    with open(tmp_path / "stdout", "wb") as out_f, open(tmp_path / "stderr", "wb") as err_f:
        proc = subprocess.Popen([sys.executable, "-c", script], stdout=out_f, stderr=err_f,
                                env={**os.environ, "BRICKFIT_TEST_HANG_MARKER": str(marker)},
                                preexec_fn=default_signals)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not marker.exists():  # seed 2's process runs (hangs) now
        time.sleep(0.1)
    try:
        assert marker.exists(), "seed 2 never started"
        assert len((tmp_path / "trials.jsonl").read_text().splitlines()) == 2
        time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    err = (tmp_path / "stderr").read_bytes()
    assert proc.returncode == 130, err.decode()
    assert b"continue with: brickfit trials --resume" in err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] and summary["n"] == 2 and summary["unfinished_seeds"] == [2, 3, 4]
    summary = resume_trials(str(tmp_path), progress=False, trial=failing_trials.quick_record)
    assert summary["n"] == 5 and summary["successes"] == 5 and summary["unfinished_seeds"] == []


def test_a_seed_run_alone_reproduces_its_record_from_a_sweep(tmp_path):
    small = TrialConfig(width=160, height=120, timeout=3.0)
    run_trials(3, "nonstop", seed=40, out=str(tmp_path / "sweep"), workers=2, base=small, progress=False)
    run_trials(1, "nonstop", seed=41, out=str(tmp_path / "alone"), base=small, progress=False)
    sweep = {r["seed"]: r for r in lines(tmp_path / "sweep")}
    alone = lines(tmp_path / "alone")[0]
    timing = {"wall_s", "tracker_estimates_per_s"}  # wall-clock measurements, not outcomes
    assert {k: v for k, v in alone.items() if k not in timing} == {k: v for k, v in sweep[41].items() if k not in timing}
    assert len(alone["trace"]["t"]) > 10


def test_the_command_line_checks_resume_and_the_time_limit(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli_main(["trials", "--resume", str(tmp_path)])
    assert e.value.code == 2 and "resume: expected a folder written by brickfit trials" in capsys.readouterr().err
    with pytest.raises(ValueError, match="time_limit_s: expected > 0 seconds"):
        TrialPool(1, time_limit_s=0)
    with pytest.raises(ValueError, match="workers: expected at least 1"):
        TrialPool(0)
