"""The exported C header gives Python's answers: compiled with the system's C compiler
against a small program, over a grid of (alpha_d, D) that holds unreachable cells, and,
with a joint range wide enough for two roots, the lowest one, as `catchplan table` reports."""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from catchplan import ball, params
from catchplan.outputs import export
from catchplan.ball import inverse

HARNESS = r"""
#include <stdio.h>
#include "catchplan.h"
int main(void) {
    char kind; double a, b;
    while (scanf(" %c %lf %lf", &kind, &a, &b) == 3) {
        if (kind == 'q') {
            double q = 0.0;
            int rc = catchplan_q1d(a, b, &q);
            printf("%d %.17g\n", rc, rc == CATCHPLAN_OK ? q : 0.0);
        } else {
            printf("%.17g\n", catchplan_alpha(a, b));
        }
    }
    return 0;
}
"""


def _compile(tmp_path: Path, p, model: str) -> Path:
    cc = shutil.which("cc")
    if cc is None:
        pytest.fail("no C compiler (cc) on this machine")
    (tmp_path / "catchplan.h").write_text(export.c_header(p, model, "test"))
    (tmp_path / "harness.c").write_text(HARNESS)
    exe = tmp_path / "harness"
    r = subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic",
                        "-o", str(exe), str(tmp_path / "harness.c"), "-lm"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return exe


def _ask(exe: Path, lines: list[str]) -> list[str]:
    r = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout.split("\n")[:len(lines)]


CASES = [
    ("routh", {}),
    ("stronge", {}),
    ("coulomb", {}),
    ("paper", {}),
    # a joint range wide enough that several q1 give one alpha_d: the lowest is reported
    ("coulomb", {"finger.q1_min": -3.0, "finger.q1_max": 3.0, "finger.tip_radius": 0.005}),
]


@pytest.mark.parametrize("model,over", CASES, ids=["routh", "stronge", "coulomb", "paper", "wide-range"])
def test_the_header_gives_pythons_q1d_and_alpha(tmp_path, model, over):
    p = params.load(overrides=over)
    exe = _compile(tmp_path, p, model)
    Ds = np.round(np.arange(0.0, 0.17, 0.005), 6)  # past the reach: unreachable cells
    alphas = np.radians(np.arange(-80.0, 81.0, 10.0))
    asked, want, several = [], [], 0
    for D in Ds:
        for a in alphas:
            inv = ball.q1d(float(a), float(D), p, model)
            asked.append(f"q {float(a)!r} {float(D)!r}")
            want.append(inv.q1d if inv.reachable else None)
            several += len(inv.roots) > 1
    got = _ask(exe, asked)
    unreachable = sum(w is None for w in want)
    assert 0 < unreachable < len(want)
    for line, w, q in zip(got, want, asked):
        rc, value = line.split()
        if w is None:
            assert rc == "1", q
        else:
            assert rc == "0", q
            assert float(value) == pytest.approx(w, abs=1e-9), q
    if over:
        assert several > 0  # the wide range really has cells with two roots
    q1s = np.radians(np.arange(-150.0, 151.0, 7.5))
    fw = [f"a {float(q)!r} {float(D)!r}" for q in q1s for D in Ds[::3]]
    ref = [float(ball.knock(q, D, p, model).alpha) for q in q1s for D in Ds[::3]]
    valid = 0
    for line, r in zip(_ask(exe, fw), ref):
        g = float(line)
        if math.isnan(r):
            assert math.isnan(g)
        else:
            valid += 1
            assert g == pytest.approx(r, abs=1e-9)
    assert valid > 20


def test_the_fast_unreachable_answer_holds_at_the_reachable_edge(tmp_path):
    """The table's cell bounds answer 'unreachable' without the scan: a quarter into
    every table cell (a D they were not made at), alpha_d 0.5-12 deg either side of
    each reachable range's ends (and inside them), the header agrees with Python's q1d,
    root for root. The control:
    the bounds would reject, where they claim anything, within 12 deg of the reachable
    hull at most D (so the asks 12 deg out do take the fast answer)."""
    p = params.load()
    exe = _compile(tmp_path, p, "coulomb")
    t = export.run_table(p, "coulomb")
    claims = np.isfinite(t.reject_lo)
    # a quarter into each cell, alternately from either end: D the bounds were not made at
    Ds = (np.arange(claims.size) + np.where(np.arange(claims.size) % 2, 0.75, 0.25)) * t.step
    deltas = np.radians([0.5, 2.0, 4.0, 8.0, 12.0])
    asked_a, asked_d, tight, claimed = [], [], 0, 0
    for D in Ds:
        j = int(D // t.step)
        for lo, hi in inverse.alpha_ranges(float(D), p, "coulomb"):
            for d in deltas:
                for a in (lo - d, hi + d, lo + d, hi - d):
                    asked_a.append(float(np.angle(np.exp(1j * a))))
                    asked_d.append(float(D))
        if claims[j]:
            lo, hi = export._hull(inverse.branches(float(D), p, "coulomb"))
            claimed += 1
            tight += bool(t.reject_lo[j] > lo - deltas[-1] and t.reject_hi[j] < hi + deltas[-1])
    want = inverse.q1d_many(np.array(asked_a), np.array(asked_d), p, "coulomb")
    got = _ask(exe, [f"q {a!r} {d!r}" for a, d in zip(asked_a, asked_d)])
    for line, w, a, d in zip(got, want, asked_a, asked_d):
        rc, value = line.split()
        if math.isnan(w):
            assert rc == "1", (a, d)
        else:
            assert rc == "0", (a, d)
            assert float(value) == pytest.approx(w, abs=1e-9), (a, d)
    assert np.isnan(want).sum() > 100 and np.isfinite(want).sum() > 100
    assert claimed > 0.7 * Ds.size and tight > 0.8 * claimed


def test_bad_input_and_the_command(tmp_path):
    from click.testing import CliRunner

    from catchplan.cli import cli

    out = tmp_path / "h.h"
    r = CliRunner().invoke(cli, ["export", "--lang", "c", "--set", "contact.e=0.7", "-o", str(out)])
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert "#include <math.h>" in text and "malloc" not in text and "contact.e" in text
    assert text.count("#include") == 1
    exe = tmp_path / "bad"
    (tmp_path / "catchplan.h").write_text(text)
    (tmp_path / "bad.c").write_text(
        '#include <stdio.h>\n#include "catchplan.h"\n'
        'int main(void){double q=7; printf("%d %d %g\\n", catchplan_q1d(NAN, 0.04, &q),'
        ' catchplan_q1d(0.0, INFINITY, &q), q); return 0;}\n')
    subprocess.run([shutil.which("cc") or "cc", "-std=c99", "-o", str(exe), str(tmp_path / "bad.c"),
                    "-lm"], check=True, timeout=300)
    assert subprocess.run([str(exe)], capture_output=True, text=True).stdout.split() == ["2", "2", "7"]


EDGES = r"""
#include <float.h>
#include <stdio.h>
#include "catchplan.h"
int main(void) {
    const double Ds[] = {-0.01, -DBL_MIN, -1e300, 1.07e6, 1e7, 1e300, DBL_MAX, -DBL_MAX};
    for (unsigned i = 0; i < sizeof Ds / sizeof Ds[0]; i++) {
        double q = 7.0;
        int rc = catchplan_q1d(0.0, Ds[i], &q);
        printf("%d %g %d\n", rc, q, isnan(catchplan_alpha(-0.5, Ds[i])));
    }
    return 0;
}
"""


def _cc() -> str:
    cc = shutil.which("cc")
    if cc is None:
        pytest.fail("no C compiler (cc) on this machine")
    return cc


def _sanitizers(cc: str, tmp_path: Path) -> list[str]:
    """``-fsanitize=address,undefined`` (undefined behaviour fatal) where this compiler
    builds and runs with it, else no flags."""
    flags = ["-fsanitize=address,undefined", "-fno-sanitize-recover=undefined"]
    probe = tmp_path / "probe.c"
    probe.write_text("int main(void) { return 0; }\n")
    exe = tmp_path / "probe"
    ok = subprocess.run([cc, *flags, "-o", str(exe), str(probe)], capture_output=True,
                        timeout=120).returncode == 0
    return flags if ok and subprocess.run([str(exe)], timeout=60).returncode == 0 else []


@pytest.mark.parametrize("model", ["routh", "coulomb"])
def test_every_input_python_refuses_is_refused_in_bounded_time(tmp_path, model):
    """A negative D is bad input (Python refuses it), a D past the table's (1.07e6 m once
    overflowed an int cast) or DBL_MAX is out of reach, and all of it returns, under the
    address and undefined-behaviour sanitizers where the compiler has them."""
    cc = _cc()
    (tmp_path / "catchplan.h").write_text(export.c_header(params.load(), model, "test"))
    (tmp_path / "edges.c").write_text(EDGES)
    exe = tmp_path / "edges"
    flags = _sanitizers(cc, tmp_path)
    r = subprocess.run([cc, "-std=c99", "-O1", "-g", *flags, "-o", str(exe),
                        str(tmp_path / "edges.c"), "-lm"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    rows = [line.split() for line in run.stdout.splitlines()]
    with pytest.raises(ball.Unreachable):
        ball.require_D(1.07e6, params.load(), model)  # Python: nothing reachable there
    # negative D: bad input, q untouched; the far D: unreachable; alpha NaN everywhere
    assert [r[0] for r in rows] == ["2", "2", "2", "1", "1", "1", "1", "2"], rows
    assert all(r[1] == "7" for r in rows) and all(r[2] == "1" for r in rows)


def test_the_header_links_into_two_translation_units(tmp_path):
    """Two .c files of one program include the header: it links (its functions are
    static inline) and each gives the same answer."""
    cc = _cc()
    (tmp_path / "catchplan.h").write_text(export.c_header(params.load(), "routh", "test"))
    (tmp_path / "a.c").write_text('#include "catchplan.h"\n'
                                  'double a_q1d(void) { double q = 0; catchplan_q1d(0.0, 0.04, &q);'
                                  ' return q; }\n')
    (tmp_path / "main.c").write_text('#include <stdio.h>\n#include "catchplan.h"\n'
                                     'double a_q1d(void);\n'
                                     'int main(void) { double q = 0; catchplan_q1d(0.0, 0.04, &q);'
                                     ' printf("%.17g %.17g\\n", q, a_q1d()); return 0; }\n')
    exe = tmp_path / "two"
    r = subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic",
                        "-o", str(exe), str(tmp_path / "main.c"), str(tmp_path / "a.c"), "-lm"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    mine, theirs = map(float, subprocess.run([str(exe)], capture_output=True, text=True,
                                             timeout=60).stdout.split())
    assert mine == theirs == pytest.approx(ball.q1d(0.0, 0.04, params.load(), "routh").q1d,
                                           abs=1e-9)


def test_export_refuses_what_it_cannot_print_and_lists_what_it_can(tmp_path):
    """Parameters under which nothing is reachable are refused as `table` refuses them
    (exit 2, nothing written), and --model offers exactly the models it prints."""
    from click.testing import CliRunner

    from catchplan.cli import cli

    out = tmp_path / "h.h"
    bad = ["--set", "finger.q1_min=1.4", "--set", "finger.q1_max=1.5"]
    r = CliRunner().invoke(cli, ["export", *bad, "-o", str(out)])
    assert r.exit_code == 2 and "reaches the ball at no D" in r.output and not out.exists()
    assert CliRunner().invoke(cli, ["table", "--D", "4", *bad]).exit_code == 2  # the same set-up
    from catchplan.ball.models import BALL_MODELS

    assert export.exportable() == ["coulomb", "paper", "routh", "stronge"]
    assert export.DEFAULT_EXPORT_MODEL == "routh"
    help_text = " ".join(CliRunner().invoke(cli, ["export", "--help"]).output.split())
    assert "[coulomb|paper|routh|stronge]" in help_text
    # every registered model the header cannot hold (no closed or bounded form) is refused
    others = [m for m in BALL_MODELS.names() if m not in export.exportable()]
    assert others
    for m in others:
        r = CliRunner().invoke(cli, ["export", "--model", m, "-o", str(out)])
        assert r.exit_code == 2 and not out.exists()
