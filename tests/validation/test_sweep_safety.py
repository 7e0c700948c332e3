"""Nothing lost, nothing doubled: what a sweep may write to, and how it ends.

A file that is not a sweep log is refused and left untouched; a second writer is refused;
a log's every line is checked; the same (cell, trial) is counted once; SIGTERM ends a
pool sweep and its workers at once; written files keep the permissions a user expects.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from catchplan.cli import cli
from catchplan.validation import sweep

EXE = Path(sys.executable).with_name("catchplan")
SMALL = ["sweep", "--D", "6", "--trials", "1", "--vision", "ideal"]


def run(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def _one_line_refusal(r, fragment):
    assert r.exit_code == 2, r.output
    err = r.stderr.strip()
    assert "\n" not in err and err.startswith("catchplan: error:") and fragment in err, err


@pytest.mark.parametrize("content", [b"notes", b"notes\n", b'{"a": 1}\n', b"\x00\x01binary",
                                     b'{"cell": {"D_cm": "six"}, "trial": 0, "seed": 1, '
                                     b'"record": {"caught": true}, "setup": {"params": {}}}\n'])
def test_a_file_that_is_not_a_log_is_refused_and_left_untouched(tmp_path, content):
    f = tmp_path / "n.txt"
    f.write_bytes(content)
    _one_line_refusal(run(*SMALL, "--out", str(f)), "not a")
    assert f.read_bytes() == content
    _one_line_refusal(run("sweep", "--summary", str(f)), "not a")


def _line(trial=0, caught=True, cell=None, **over):
    line = {"cell": cell or {"D_cm": 6.0}, "trial": trial, "seed": 1,
            "record": {"caught": caught}, "setup": {"params": {}}}
    line.update(over)
    return line


@pytest.mark.parametrize("bad,why", [({"trial": "abc"}, "trial"), ({"seed": -3}, "seed"),
                                     ({"record": {"caught": "yes"}}, "caught"),
                                     ({"setup": None}, "set-up")])
def test_a_hand_edited_line_is_named(tmp_path, bad, why):
    f = tmp_path / "x.jsonl"
    second = {**_line(1), **bad}
    f.write_text(json.dumps(_line()) + "\n" + json.dumps(second) + "\n")
    with pytest.raises(sweep.SweepError, match=f"line 2 .*{why}"):
        sweep.read_log(f)


def test_each_cell_and_trial_counts_once(tmp_path):
    f = tmp_path / "d.jsonl"
    lines = [_line(0, True), _line(1, False), _line(0, True), _line(1, False)]
    f.write_text("".join(json.dumps(ln) + "\n" for ln in lines))
    (cell,) = sweep.summarize(sweep.read_log(f)[0])
    assert cell["trials"] == 2 and cell["caught"] == 1


def test_a_second_writer_is_refused(tmp_path):
    log = tmp_path / "s.jsonl"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from pathlib import Path;"
         "from catchplan.validation import sweep\n"
         f"with sweep.locked(Path({str(log)!r})):\n"
         "    print('held', flush=True); time.sleep(60)"],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        _one_line_refusal(run(*SMALL, "--out", str(log)), "another sweep is writing")
        assert not log.exists() or log.read_bytes() == b""
    finally:
        holder.kill()
        holder.wait()
    r = run(*SMALL, "--out", str(log))  # the lock is gone with its holder
    assert r.exit_code == 0, r.output


def test_duplicate_grid_values_are_refused(tmp_path):
    _one_line_refusal(run("sweep", "--D", "6,6", "--trials", "1", "--out",
                          str(tmp_path / "x.jsonl")), "twice")
    _one_line_refusal(run(*SMALL, "--vary", "vision.noise_px=0.5,0.50000000000001",
                          "--out", str(tmp_path / "x.jsonl")), "twice")
    assert not (tmp_path / "x.jsonl").exists()


def test_resume_checks_every_line_of_the_log(tmp_path):
    log = tmp_path / "s.jsonl"
    assert run("sweep", "--D", "4,6", "--trials", "1", "--vision", "ideal",
               "--out", str(log)).exit_code == 0
    lines = log.read_text().splitlines()
    other = json.loads(lines[1])
    other["setup"]["params"]["contact.mu"] = 0.9
    log.write_text(lines[0] + "\n" + json.dumps(other) + "\n")
    before = log.read_bytes()
    _one_line_refusal(run("sweep", "--D", "4,6", "--trials", "2", "--vision", "ideal",
                          "--out", str(log)), "line 2 of the log")
    assert log.read_bytes() == before


def _descendants(pgid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if int(fields[2]) == pgid and fields[0] != "Z":
                out.append(int(d.name))
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_signal_ends_a_pool_sweep_and_its_workers(tmp_path, sig):
    """SIGTERM: exit 130 like Ctrl-C, the queued trials cancelled, the workers ended.
    SIGKILL: nothing can be done in the sweep itself; its workers end with it."""
    log = tmp_path / "s.jsonl"
    proc = subprocess.Popen([str(EXE), "sweep", "--D", "2:8:1", "--trials", "4", "--vision",
                             "ideal", "--workers", "2", "--out", str(log)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and (not log.exists() or log.stat().st_size == 0):
        time.sleep(0.2)
    assert log.exists() and log.stat().st_size > 0, "no trial was logged"
    assert len(_descendants(proc.pid)) >= 3  # the sweep, its two workers (and a tracker)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    if sig == signal.SIGTERM:
        assert proc.returncode == 130, err
        assert "catchplan: aborted" in err and "Traceback" not in err
    else:
        assert proc.returncode == -signal.SIGKILL
    for _ in range(50):  # the workers notice within a moment
        if not _descendants(proc.pid):
            break
        time.sleep(0.1)
    assert _descendants(proc.pid) == []
    lines, _ = sweep.read_log(log)  # what was logged is intact, and resumable
    assert 0 < len(lines) < 28


@pytest.mark.parametrize("umask,existing", [(0o022, None), (0o077, None), (0o022, 0o640)])
def test_written_files_respect_the_umask_and_keep_an_existing_mode(tmp_path, umask, existing):
    out = tmp_path / "q.png"
    if existing is not None:
        out.write_bytes(b"old")
        out.chmod(existing)
    old = os.umask(umask)
    try:
        r = run("plot", "q1d-D", "--D", "2:8:2", "--alpha", "0", "-o", str(out))
    finally:
        os.umask(old)
    assert r.exit_code == 0, r.output
    want = existing if existing is not None else 0o666 & ~umask
    assert stat.S_IMODE(out.stat().st_mode) == want


def test_only_out_of_reach_is_a_result_any_other_error_stops_the_sweep(tmp_path, monkeypatch):
    """A trial the hand cannot reach is recorded (reachable False, its reason). Any other
    error in a trial is bad input: the sweep stops with it, and the lines written before
    stay whole -- it is not recorded as an unreachable cell."""
    from catchplan.ball.inverse import Unreachable
    from catchplan.params import ParamError, load

    jobs = sweep.plan_jobs(load(), [6.0], {}, 3, 1, 0.0, "coulomb", "ideal")
    real = sweep.sim_target

    class Failing:
        """The ball's simulator side, its second trial raising ``error``."""

        def __init__(self, error):
            self.error = error

        def __getattr__(self, name):
            return getattr(real("ball"), name)

        def run(self, p, trial):
            if trial.seed == jobs[1].seed:
                raise self.error
            return real("ball").run(p, trial)

    log = tmp_path / "a.jsonl"
    monkeypatch.setattr(sweep.jobs, "sim_target", lambda name: Failing(Unreachable("alpha_d out")))
    assert sweep.run(jobs, log) == 3
    lines, _ = sweep.read_log(log)
    assert [ln["record"].get("reachable", True) for ln in lines] == [True, False, True]
    assert lines[1]["record"]["reason"] == "alpha_d out"

    log2 = tmp_path / "b.jsonl"
    monkeypatch.setattr(sweep.jobs, "sim_target", lambda name: Failing(ParamError("x=3 is out")))
    with pytest.raises(ParamError, match="x=3 is out"):
        sweep.run(jobs, log2)
    lines, good = sweep.read_log(log2)
    assert len(lines) == 1 and good == log2.stat().st_size
