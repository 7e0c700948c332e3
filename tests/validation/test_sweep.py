"""Sweeps: derived seeds, resume after a kill, and the same records from a pool."""

import json
import math
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from catchplan.validation import sweep
from catchplan.validation.sweep.jobs import setup_difference

EXE = Path(sys.executable).with_name("catchplan")
ARGS = ["sweep", "--D", "4,6", "--vary", "q1d_offset=0:10:10", "--trials", "3",
        "--vision", "ideal", "--seed", "7"]


def _records(path):
    lines, _ = sweep.read_log(Path(path))
    return {(sweep.cell_key(ln["cell"]), ln["trial"]): ln["record"] for ln in lines}, lines


def test_seeds_depend_on_the_cell_and_trial_only():
    a = sweep.derive_seed(7, {"D_cm": 6.0, "vision.noise_px": 1.0}, 2)
    assert a == sweep.derive_seed(7, {"vision.noise_px": 1.0, "D_cm": 6.0}, 2)
    assert a != sweep.derive_seed(7, {"D_cm": 6.0, "vision.noise_px": 1.0}, 3)
    assert a != sweep.derive_seed(8, {"D_cm": 6.0, "vision.noise_px": 1.0}, 2)
    assert 0 <= a < 2**31


def test_torn_last_line_is_dropped(tmp_path):
    log = tmp_path / "s.jsonl"
    whole = (b'{"cell": {"D_cm": 6.0}, "trial": 0, "seed": 1, "record": {"caught": true}, '
             b'"setup": {"params": {}}}\n')
    log.write_bytes(whole + b'{"cell": {"D_')
    lines, good = sweep.read_log(log)
    assert len(lines) == 1 and good == len(whole)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    path = tmp_path_factory.mktemp("serial") / "s.jsonl"
    r = subprocess.run([str(EXE), *ARGS, "--out", str(path)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return _records(path)


#: The sweep of ARGS, run in a child process that SIGKILLs itself once 3 trials are logged.
KILLED_AFTER_3 = """
import os, signal, sys
from pathlib import Path
from catchplan.params import load
from catchplan.validation import sweep

def die(done, total, caught):
    if done == 3:
        os.kill(os.getpid(), signal.SIGKILL)

jobs = sweep.plan_jobs(load(), [4.0, 6.0], {"q1d_offset": [0.0, 10.0]}, 3, 7, 0.0,
                       "routh", "ideal")
sweep.run(jobs, Path(sys.argv[1]), progress=die)
"""


def test_resume_after_a_kill_loses_and_duplicates_nothing(tmp_path, serial):
    path = tmp_path / "s.jsonl"
    r = subprocess.run([sys.executable, "-c", KILLED_AFTER_3, str(path)], timeout=600)
    assert r.returncode == -signal.SIGKILL
    assert path.read_bytes().count(b"\n") == 3
    # a torn line, as a kill in the middle of a write leaves it
    with open(path, "ab") as fh:
        fh.write(b'{"cell": {"D_cm": 4.0, "q1d_off')
    r = subprocess.run([str(EXE), *ARGS, "--out", str(path)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    assert "resuming" in r.stderr and "3 of 12 trials done" in r.stderr
    recs, lines = _records(path)
    assert len(lines) == 12 and len(recs) == 12  # every trial once
    assert recs == serial[0]  # and the same records as an uninterrupted run


def test_pool_gives_the_serial_records(tmp_path, serial):
    path = tmp_path / "s.jsonl"
    r = subprocess.run([str(EXE), *ARGS, "--workers", "2", "--out", str(path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert _records(path)[0] == serial[0]


def test_summary_reads_without_running(tmp_path, serial):
    path = tmp_path / "s.jsonl"
    with open(path, "w") as fh:
        for ln in serial[1]:
            fh.write(json.dumps(ln) + "\n")
    r = subprocess.run([str(EXE), "sweep", "--summary", str(path), "--format", "json"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    cells = json.loads(r.stdout)["cells"]
    assert len(cells) == 4 and all(c["trials"] == 3 for c in cells)
    # the 10 deg offset is a control: it must not do better than the prediction at 6 cm
    at6 = {c["q1d_offset"]: c["rate"] for c in cells if c["D_cm"] == 6.0}
    assert at6[0.0] > at6[10.0]


def test_a_log_from_another_setup_is_refused(tmp_path, serial):
    path = tmp_path / "s.jsonl"
    with open(path, "w") as fh:
        fh.write(json.dumps(serial[1][0]) + "\n")
    r = subprocess.run([str(EXE), *ARGS[:-1], "8", "--out", str(path)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2 and "another --seed" in r.stderr and str(path) in r.stderr


def test_replay_reruns_one_line_exactly(tmp_path, serial):
    path = tmp_path / "s.jsonl"
    with open(path, "w") as fh:
        for ln in serial[1]:
            fh.write(json.dumps(ln) + "\n")
    r = subprocess.run([str(EXE), "validate", "--replay", str(path), "--line", "5",
                        "--format", "json", "--frames", str(tmp_path / "f")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["same_record"] and doc["record"] == serial[1][4]["record"]
    assert list((tmp_path / "f").glob("replay-line5-*.png"))


def test_success_map_draws_a_log(tmp_path, serial):
    path = tmp_path / "s.jsonl"
    with open(path, "w") as fh:
        for ln in serial[1]:
            fh.write(json.dumps(ln) + "\n")
    out = tmp_path / "map.png"
    r = subprocess.run([str(EXE), "plot", "success-map", str(path), "-o", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_dask_cluster_gives_the_serial_records(tmp_path, serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        path = tmp_path / "s.jsonl"
        r = subprocess.run([str(EXE), *ARGS, "--scheduler", cluster.scheduler_address,
                            "--out", str(path)], capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
    assert _records(path)[0] == serial[0]


def test_unreachable_scheduler_is_one_line(tmp_path):
    pytest.importorskip("distributed")
    path = tmp_path / "s.jsonl"
    r = subprocess.run([str(EXE), *ARGS, "--scheduler", "tcp://127.0.0.1:9", "--out",
                        str(path)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "cannot connect" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not path.exists()


CYL_ARGS = ["sweep", "--target", "cylinder", "--theta", "50", "--vary", "strike_offset_ms=0:3:3",
            "--trials", "1", "--seed", "3"]


def test_cylinder_sweep_pool_serial_summary_replay_and_map(tmp_path):
    """A cylinder sweep: the same records in a pool and serially; the summary, a replay of
    one line and the success map read its log."""
    logs = {}
    for name, extra in (("serial", []), ("pool", ["--workers", "2"])):
        logs[name] = tmp_path / f"{name}.jsonl"
        r = subprocess.run([str(EXE), *CYL_ARGS, *extra, "--out", str(logs[name])],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
    serial_recs, lines = _records(logs["serial"])
    assert _records(logs["pool"])[0] == serial_recs
    assert all(ln["setup"]["target"] == "cylinder" and "theta_deg" in ln["cell"] for ln in lines)
    r = subprocess.run([str(EXE), "sweep", "--summary", str(logs["serial"]), "--format", "json"],
                       capture_output=True, text=True, timeout=120)
    cells = json.loads(r.stdout)["cells"]
    assert [c["strike_offset_ms"] for c in cells] == [0.0, 3.0]
    assert all(c["theta_deg"] == 50.0 and "omega_meas_mean_rad_s" in c for c in cells)
    r = subprocess.run([str(EXE), "validate", "--replay", str(logs["serial"]), "--line", "2",
                        "--format", "json"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["same_record"]
    out = tmp_path / "map.png"
    r = subprocess.run([str(EXE), "plot", "success-map", str(logs["serial"]), "-o", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _cell(D, a, k, n):
    from catchplan.stats import wilson

    lo, hi = wilson(k, n)
    return {"D_cm": D, "alpha_d": a, "trials": n, "caught": k, "rate": k / n,
            "wilson95_low": lo, "wilson95_high": hi}


def test_choose_alpha_takes_the_surest_neighbourhood_then_the_widest_window():
    import math

    from catchplan.ball import sensitivity as sens
    from catchplan.params import load
    from catchplan.validation.design import choose
    from catchplan.validation.targets import sim_target
    from catchplan.validation.targets.ball import sim_params

    p = load()
    cells = [_cell(6.0, 0.0, 9, 10), _cell(6.0, -20.0, 10, 10), _cell(6.0, 10.0, 3, 10),
             _cell(4.0, -30.0, 10, 10), _cell(4.0, -20.0, 10, 10), _cell(4.0, -10.0, 10, 10),
             _cell(4.0, 0.0, 10, 10), _cell(4.0, 10.0, 3, 10)]
    got = {r["D_cm"]: r for r in choose(cells, sim_target("ball"), p, "coulomb")}
    # at 6 cm: -20 deg and its neighbour catch surest; 0 deg sits next to a failing cell
    assert got[6.0]["alpha_d"] == -20.0
    # at 4 cm -30, -20 and -10 deg have catching neighbours on both sides (0 deg does not):
    # the widest analytic window among them wins
    width = {a: sens.sensitivity(math.radians(a), 0.04, sim_params(p, 0.04, math.radians(a), "coulomb"),
                                 "coulomb").window_width for a in (-30.0, -20.0, -10.0)}
    assert got[4.0]["alpha_d"] == max(width, key=width.get)
    assert got[4.0]["window_deg"] == pytest.approx(math.degrees(max(width.values())))


def test_choose_alpha_needs_a_log_that_varies_alpha(tmp_path, serial):
    path = tmp_path / "s.jsonl"
    with open(path, "w") as fh:
        for ln in serial[1]:
            fh.write(json.dumps(ln) + "\n")
    r = subprocess.run([str(EXE), "sweep", "--summary", str(path), "--choose-alpha"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "varies alpha_d" in r.stderr


def _line(D, a, trial, caught, reachable=True):
    rec = {"caught": caught, **({} if reachable else {"reachable": False})}
    return {"cell": {"D_cm": D, "alpha_d": a}, "trial": trial, "seed": trial,
            "record": rec, "setup": {"params": {}}}


def test_compare_sets_each_control_cell_against_the_strategy_at_its_coordinates():
    lines = ([_line(2.0, -20.0, i, True) for i in range(10)]
             + [_line(2.0, 0.0, i, i < 4) for i in range(12)]
             + [_line(4.0, -20.0, i, i < 5, reachable=i < 8) for i in range(10)]
             + [_line(4.0, 0.0, i, i < 5) for i in range(10)])
    rows = sweep.compare(lines, "alpha_d", -20)
    assert [(r["D_cm"], r["alpha_d"]) for r in rows] == [(2.0, 0.0), (4.0, 0.0)]
    a, b = rows
    assert (a["caught"], a["reachable"], a["control_caught"], a["control_reachable"]) == (10, 10, 4, 12)
    # 10/10 against 4/12 (14 caught of 22): the tables no more probable than the one seen
    # put 10 or 2 of the 14 in the first group (3 is already 1440/495 times likelier)
    want = (math.comb(10, 10) * math.comb(12, 4) + math.comb(10, 2) * math.comb(12, 12)) \
        / math.comb(22, 14)
    assert a["fisher_p"] == pytest.approx(want, rel=1e-9)
    assert (b["caught"], b["reachable"], b["rate"]) == (5, 8, 5 / 8)  # unreachable apart
    with pytest.raises(sweep.SweepError, match="does not vary 'vision.noise_px'"):
        sweep.compare(lines, "vision.noise_px", 0)
    with pytest.raises(sweep.SweepError, match=r"no cell of the log has alpha_d = 5 \(it has -20, 0\)"):
        sweep.compare(lines, "alpha_d", 5)


def test_compare_cli_on_the_committed_alpha_sweep():
    log = Path(__file__).parents[2] / "figures" / "ball-alpha.jsonl"
    r = subprocess.run([str(EXE), "sweep", "--summary", str(log), "--compare", "alpha_d=0",
                        "--format", "json"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["strategy"] == {"alpha_d": 0.0} and doc["versions"] and doc["params"]
    cells = {(c["D_cm"], c["alpha_d"]): c for c in sweep.summarize(sweep.read_log(log)[0])}
    for row in doc["comparisons"]:
        s, c = cells[(row["D_cm"], 0.0)], cells[(row["D_cm"], row["alpha_d"])]
        assert (row["caught"], row["control_caught"]) == (s["caught"], c["caught"])
        assert row["control_reachable"] == c["trials"] - c["unreachable"]
    # at 2 cm the paper's alpha_d = 0 catches none of 10 and -20 deg all 10
    row = next(r for r in doc["comparisons"] if (r["D_cm"], r["alpha_d"]) == (2.0, -20.0))
    assert (row["caught"], row["control_caught"]) == (0, 10)
    assert row["fisher_p"] == pytest.approx(2 / math.comb(20, 10))


def test_compare_logs_pairs_the_cells_two_logs_share():
    strategy = [_line(2.0, 0.0, i, i < 9) for i in range(10)] + [_line(4.0, 0.0, i, True) for i in range(10)]
    control = [_line(2.0, 0.0, i, i < 2) for i in range(10)] + [_line(6.0, 0.0, i, True) for i in range(10)]
    for ln in control:
        ln["setup"] = {"params": {}, "model": "paper"}
    (row,) = sweep.compare_logs(strategy, control)  # 4 and 6 cm are in one log only
    assert (row["D_cm"], row["caught"], row["control_caught"]) == (2.0, 9, 2)
    # 9/10 against 2/10 (11 of 20): the tables as rare as the one seen or rarer put 9, 10,
    # 2 or 1 of the 11 in the first group
    prob = [math.comb(10, a) * math.comb(10, 11 - a) / math.comb(20, 11) for a in range(1, 11)]
    assert row["fisher_p"] == pytest.approx(sum(q for q in prob if q <= prob[9 - 1] * (1 + 1e-9)))
    # a key only the strategy log has (what its --strategy chose) is reported, not matched
    other = [{**ln, "cell": {"D_cm": ln["cell"]["D_cm"]}} for ln in control]
    (row2,) = sweep.compare_logs(strategy, other)
    assert row2["fisher_p"] == row["fisher_p"] and row2["alpha_d"] == 0.0
    # ... but a key only the control log has is not, and neither are cells it cannot tell apart
    with pytest.raises(sweep.SweepError, match="vary different keys"):
        sweep.compare_logs(other, strategy)
    two = strategy + [_line(2.0, 10.0, i, False) for i in range(10)]
    with pytest.raises(sweep.SweepError, match="do not tell its cells apart"):
        sweep.compare_logs(two, other)
    cyl = [{**ln, "setup": {"params": {}, "target": "cylinder"}} for ln in control]
    with pytest.raises(sweep.SweepError, match="different targets"):
        sweep.compare_logs(strategy, cyl)
    with pytest.raises(sweep.SweepError, match="share no cell"):
        sweep.compare_logs(strategy[10:], control[10:])


def test_compare_logs_pairs_the_same_trials_of_two_engines():
    """Two logs of one grid and seed (another engine): each trial is paired with its twin,
    and same_verdict counts those judged alike; trials of other seeds are not paired."""
    a = [_line(2.0, 0.0, i, i < 6) for i in range(10)]
    b = [_line(2.0, 0.0, i, i < 4 or i == 9) for i in range(10)]
    for ln in a:
        ln["record"]["rests"] = ln["trial"] < 8
    for ln in b:
        ln["setup"] = {"params": {}, "engine": "mujoco"}
        ln["record"]["rests"] = True
    (row,) = sweep.compare_logs(a, b)
    # alike: trials 0-3 (both caught) and 6-8 (neither); 4, 5 and 9 differ
    assert (row["paired"], row["same_verdict"]) == (10, 7)
    # resting: a's 0-7 rest like all of b's; 8 and 9 differ
    assert row["same_rest"] == 8
    shifted = [{**ln, "seed": ln["seed"] + 1000} for ln in b]
    (row,) = sweep.compare_logs(a, shifted)
    assert (row["paired"], row["same_verdict"]) == (0, 0)


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(args, env):
    return subprocess.Popen([str(EXE.with_name("dask")), *args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _wait_for_workers(address: str, n: int) -> None:
    import time

    import distributed

    with distributed.Client(address, timeout="30s") as c:
        end = time.monotonic() + 90
        while len(c.scheduler_info()["workers"]) < n:
            if time.monotonic() > end:
                pytest.fail(f"the cluster at {address} has not {n} workers")
            time.sleep(0.5)


def test_a_cluster_started_from_its_command_line_gives_the_serial_records(tmp_path, serial):
    """A scheduler and workers started as users start them (``dask scheduler``, ``dask
    worker ADDRESS --nworkers 2``): workers without the pin in their environment load numpy
    first and compute otherwise, so the sweep is refused in one line before any job and no
    log is written (the control); workers started with it give the serial records bit for
    bit."""
    import os
    import time

    pytest.importorskip("distributed")
    from catchplan import _numerics

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bare = {k: v for k, v in os.environ.items() if k not in _numerics.PIN}
    scheduler = _start(["scheduler", "--host", "127.0.0.1", "--port", str(port),
                        "--no-dashboard"], bare)
    workers = []
    try:
        time.sleep(2)
        workers.append(_start(["worker", address, "--nworkers", "2", "--nthreads", "1",
                               "--no-dashboard"], bare))
        _wait_for_workers(address, 2)
        refused = tmp_path / "refused.jsonl"
        r = subprocess.run([str(EXE), *ARGS, "--scheduler", address, "--out", str(refused)],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "compute with other numerics ('not pinned', here 'pinned')" in r.stderr
        assert _numerics.environment() in r.stderr and not refused.exists()
        workers.pop().terminate()
        time.sleep(2)
        workers.append(_start(["worker", address, "--nworkers", "2", "--nthreads", "1",
                               "--no-dashboard"], {**bare, **_numerics.PIN}))
        _wait_for_workers(address, 2)
        path = tmp_path / "s.jsonl"
        r = subprocess.run([str(EXE), *ARGS, "--scheduler", address, "--out", str(path)],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        assert _records(path)[0] == serial[0]
    finally:
        for w in workers:
            w.terminate()
        scheduler.terminate()
        for proc in (*workers, scheduler):
            proc.wait(30)


def test_a_success_map_per_value_of_a_further_key(tmp_path):
    """``--panel plain``: the strike's map beside the plain close's, each cell the log's
    own count (the two panels' cells together are the log's cells)."""
    from catchplan.outputs import plots
    from catchplan.targets import TARGETS
    from catchplan.validation import sweep

    log = Path(__file__).resolve().parents[2] / "figures" / "cylinder-axial.jsonl"
    out = tmp_path / "envelope.png"
    r = subprocess.run([str(EXE), "plot", "success-map", str(log), "--y", "drop.axial",
                        "--panel", "plain", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 10_000
    cells = sweep.summarize(sweep.read_log(log)[0])
    panels = [(f"plain = {v:g}", [c for c in cells if c["plain"] == v]) for v in (0.0, 1.0)]
    fig = plots.fig_success_maps(panels, TARGETS.get("cylinder").axis, "drop.axial")
    texts = [{t.get_text() for t in ax.texts} for ax in fig.axes[:2]]
    for (_, got), shown in zip(panels, texts):
        assert {f"{c['caught']}/{c['trials']}" for c in got} == {t.split("\n")[0] for t in shown}


def test_a_summary_reads_a_log_as_a_resume_does(tmp_path):
    """A log resumed across a change of parameter names (lines that hold ``mujoco.contact_ms``
    and lines that do not, at the value the contact times give) is one sweep's, as the
    resume judged it; a line of another set-up is refused in one line."""
    src = Path(__file__).resolve().parents[2] / "figures" / "ball-noise.jsonl"
    first, second = (json.loads(x) for x in src.read_text().splitlines()[:2])
    assert "mujoco.contact_ms" in first["setup"]["params"]
    del second["setup"]["params"]["mujoco.contact_ms"]
    log = tmp_path / "resumed.jsonl"
    log.write_text(json.dumps(first) + "\n" + json.dumps(second) + "\n")
    r = subprocess.run([str(EXE), "sweep", "--summary", str(log)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    second["setup"]["params"]["contact.e"] = 0.5
    log.write_text(json.dumps(first) + "\n" + json.dumps(second) + "\n")
    r = subprocess.run([str(EXE), "sweep", "--summary", str(log)], capture_output=True, text=True)
    assert r.returncode == 2 and "line 2 has another" in r.stderr and "contact.e" in r.stderr


def test_a_log_resumes_whatever_another_engines_settings_are():
    """Another engine's settings do not touch a trial, so a pybullet log's set-up is the same
    whatever ``mujoco.*`` says; a MuJoCo log's is not, and a parameter of the trial (the
    control: ``contact.mu``) is another set-up in both."""
    src = Path(__file__).resolve().parents[2] / "figures" / "ball-noise.jsonl"
    got = json.loads(src.read_text().splitlines()[0])["setup"]
    assert "engine" not in got  # a pybullet log (the legacy engine, named by no key)

    def changed(key, value, engine=None):
        want = json.loads(json.dumps(got))
        want["params"][key] = value
        if engine is not None:
            want["engine"] = engine
        return want

    assert sweep.same_setup(got, json.loads(json.dumps(got)))
    assert sweep.same_setup(got, changed("mujoco.impratio", 5.0))
    assert not sweep.same_setup(got, changed("contact.mu", 0.3))
    assert "contact.mu" in setup_difference(got, changed("contact.mu", 0.3))
    on_mujoco = {**json.loads(json.dumps(got)), "engine": "mujoco"}
    assert sweep.same_setup(on_mujoco, changed("mujoco.impratio", 10.0, "mujoco"))
    assert not sweep.same_setup(on_mujoco, changed("mujoco.impratio", 5.0, "mujoco"))
    assert "mujoco.impratio" in setup_difference(on_mujoco,
                                                       changed("mujoco.impratio", 5.0, "mujoco"))


def test_a_success_maps_title_names_the_action_every_cell_shares():
    """A log of plain closes only is titled a plain close; a log whose cells strike (all or
    some) names the strikes' planning model, as before."""
    from catchplan.targets import TARGETS
    from cli.plot_cmd import _fixed

    sim = sweep.sim_target("cylinder")
    setup = {"model": "cascade", "vision": "render"}
    axis = TARGETS.get("cylinder").axis.key
    root = Path(__file__).resolve().parents[2] / "figures"
    plain = sweep.read_log(root / "cylinder-lean.jsonl")[0]
    mixed = sweep.read_log(root / "cylinder-axial.jsonl")[0]
    fixed = _fixed(plain, axis)
    assert fixed == {"plain": 1.0}
    title = sim.map_title(setup, 640, ["plain", "open_lean_deg"], fixed)
    assert "plain close" in title and "strike" not in title
    assert "fingers open 75" in sim.map_title(setup, 1, [], {"plain": 1.0, "open_lean_deg": 75.0})
    assert "plain" not in _fixed(mixed, axis)
    assert "strike planned by cascade" in sim.map_title(setup, 1, ["plain"], _fixed(mixed, axis))
    assert "strike planned by cascade" in sim.map_title(setup, 1, [], {"plain": 0.0})
