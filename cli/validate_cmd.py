"""``catchplan validate``: seeded catches in the PyBullet simulator, judged by one rule."""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import click

from catchplan.models import BALL_MODELS, DEFAULT_BALL_MODEL

from .common import (InputError, ball_simulation_request, dumps_json, envelope, format_option,
                     format_rows, load_params, note, out, param_options)

TRIAL_COLUMNS = ["D_cm", "seed", "caught", "q1d_deg", "q1_contact_deg", "alpha_pred_deg",
                 "alpha_meas_deg", "contact_fingers", "reason"]
CELL_COLUMNS = ["D_cm", "trials", "caught", "rate", "wilson95_low", "wilson95_high",
                "alpha_error_mean_deg", "q1_error_mean_deg"]


@click.command("validate", short_help="Run seeded catches in the simulator and judge them.")
@click.option("--target", type=click.Choice(["ball", "cylinder"]), default="ball",
              show_default=True, help="What is caught (the cylinder is not simulated yet).")
@click.option("--D", "d_text", default="6", show_default=True, metavar="CM",
              help="Drop offset(s) D from the hand centre, in cm: 6, 2,4,6,8 or 2:8:2.")
@click.option("--alpha", "alpha_deg", type=float, default=0.0, show_default=True,
              metavar="DEG", help="Wanted direction alpha_d after the knock, degrees.")
@click.option("--model", type=click.Choice(BALL_MODELS.names()), default=DEFAULT_BALL_MODEL,
              show_default=True, help="Impact model that predicts q1d.")
@click.option("--q1d", "q1d_deg", type=float, default=None, metavar="DEG",
              help="Knock at this root angle instead of the prediction (for controls).")
@click.option("--q1d-offset", "q1d_offset_deg", type=float, default=0.0, show_default=True,
              metavar="DEG", help="Knock at the predicted q1d plus this many degrees (controls).")
@click.option("--passive", is_flag=True,
              help="No knock: the fingers just close when the ball arrives (a control).")
@click.option("--trials", type=click.IntRange(1, 100000), default=1, show_default=True,
              help="Trials per D.")
@click.option("--seed", type=click.IntRange(0, 2**31 - 1), default=0, show_default=True,
              help="Seed of the first trial; trial i uses seed + i.")
@click.option("--vision", type=click.Choice(["render", "ideal"]), default="render",
              show_default=True,
              help="render: the controller sees only the two cameras' images; ideal: the "
                   "true position (debugging only).")
@click.option("--noise-px", type=float, default=None, metavar="PX",
              help="Centroid noise [px] (vision.noise_px).")
@click.option("--latency-ms", type=float, default=None, metavar="MS",
              help="Vision latency [ms] (vision.latency_ms).")
@click.option("--substeps", type=click.IntRange(1, 100), default=8, show_default=True,
              help="Physics steps per 1 ms tick.")
@click.option("--gui", is_flag=True, help="Watch in pybullet's GUI, 10x slower than real "
                                         "time (needs a display).")
@click.option("--frames", "frames_dir", type=click.Path(file_okay=False), default=None,
              metavar="DIR", help="Write a filmstrip PNG per trial (frames every 10 ms "
                                  "around the knock, from a third camera) into DIR.")
@click.option("--replay", "replay_path", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.jsonl", help="Re-run one trial of a `catchplan sweep` log exactly "
                                         "(with --line; combine with --gui or --frames).")
@click.option("--line", "line_no", type=click.IntRange(1, None), default=None,
              help="With --replay: the log line (1 = first) to re-run.")
@format_option
@param_options
def command(replay_path, line_no, target, d_text, alpha_deg, model, q1d_deg, q1d_offset_deg, passive, trials, seed, vision,
            noise_px, latency_ms, substeps, gui, frames_dir, fmt, preset, config, sets):
    """Validate predicted catches in the PyBullet simulator.

    Each trial drops the ball at offset D, renders both 128x128 cameras every 1 ms tick,
    segments and triangulates the ball, and lets the visual-feedback controller knock it at
    the predicted q1d (the chosen model, given the simulator's fingertip radius and the
    effective mass read from its mass matrix); after the knock fingers R and L close (the
    middle finger stays parked). A trial is caught when, in the 0.1 s up to 0.5 s after
    the knock, the ball stays between the side fingers' bases above the palm, touches the
    hand, and moves less than 5 cm/s on average.

    Text output: a row per trial, then a row per D with the success rate and its 95 %
    Wilson interval, and the mean error of the measured against the predicted U_alpha.

    \b
    Examples:
      catchplan validate --D 6
      catchplan validate --D 2,4,6,8 --trials 10 --format json
      catchplan validate --D 6 --q1d-offset 20 --trials 10   # a control that must fail
      catchplan validate --D 6 --passive --trials 10      # no knock
      catchplan validate --D 6 --frames figures/
    """
    if gui and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                         or os.environ.get("WAYLAND_DISPLAY")):
        # pybullet's GUI ends the whole process when it finds no X server
        raise InputError("--gui needs a display, and DISPLAY is not set")
    if replay_path is not None or line_no is not None:
        _replay(replay_path, line_no, substeps, gui, frames_dir, fmt)
        return
    Ds = ball_simulation_request(target, d_text, alpha_deg, "validated")
    if q1d_deg is not None and (not math.isfinite(q1d_deg) or abs(q1d_deg) > 150.0):
        raise InputError(f"--q1d={q1d_deg:g} is out of range; valid range [-150, 150] deg")
    if not math.isfinite(q1d_offset_deg) or abs(q1d_offset_deg) > 90.0:
        raise InputError(f"--q1d-offset={q1d_offset_deg:g} is out of range; valid range [-90, 90] deg")
    if passive and (q1d_deg is not None or q1d_offset_deg != 0.0):
        raise InputError("--q1d/--q1d-offset and --passive exclude each other (a passive catch "
                         "has no knock)")
    extra = list(sets)
    if noise_px is not None:
        extra.append(f"vision.noise_px={noise_px}")
    if latency_ms is not None:
        extra.append(f"vision.latency_ms={latency_ms}")
    p = load_params(preset, config, extra)
    if frames_dir is not None:
        fd = Path(frames_dir)
        if fd.exists() and not fd.is_dir():
            raise InputError(f"--frames {frames_dir!r} is not a folder")
        fd.mkdir(parents=True, exist_ok=True)

    from catchplan import ball as ball_model
    from catchplan.validation.episode import RULE, BallTrial
    from catchplan.validation.run import overall, run_cells

    alpha = math.radians(alpha_deg)
    if q1d_deg is None and not passive:
        for D_cm in Ds:
            ball_model.require_D(D_cm / 100, p, model)

    def make(D, s):
        return BallTrial(D=D, alpha_d=alpha, model=model,
                         q1d_override=None if q1d_deg is None else math.radians(q1d_deg),
                         q1d_offset=math.radians(q1d_offset_deg),
                         knock=not passive, vision=vision, seed=s)

    def progress(done, total):
        if total > 1:
            click.echo(f"\rcatchplan: trial {done}/{total}", err=True, nl=done == total)

    cells = run_cells(p, [D / 100 for D in Ds], trials, seed, make, progress=progress,
                      substeps=substeps, gui=gui, frames=frames_dir is not None)
    if frames_dir is not None:
        _write_frames(cells, Path(frames_dir))
    records = [r.to_json() for c in cells for r in c.records]
    summaries = [c.summary() for c in cells]
    what = "passive" if passive else (f"q1d={q1d_deg:g} deg" if q1d_deg is not None else model)
    if q1d_offset_deg:
        what += f" {q1d_offset_deg:+g} deg"
    total = overall(cells)
    if fmt == "json":
        doc = envelope(model, p, rule=RULE, vision=vision, alpha_d_deg=alpha_deg,
                       q1d_override_deg=q1d_deg, q1d_offset_deg=q1d_offset_deg,
                       passive=passive, seed=seed,
                       summary=total, cells=summaries, records=records)
        out(dumps_json(doc) + "\n")
        return
    if fmt == "csv":
        out(format_rows(records, "csv", TRIAL_COLUMNS + ["alpha_error_deg", "t_knock_s",
                                                        "effective_mass_kg"]))
        return
    out(format_rows(records, "text", TRIAL_COLUMNS,
                    header=f"ball catch, {what}, alpha_d {alpha_deg:g} deg, vision {vision}; "
                           f"rule: {RULE}"))
    out("\n" + format_rows(summaries, "text", CELL_COLUMNS, header="per D") )
    out(f"# all: {total['caught']}/{total['trials']} caught, rate {total['rate']:.2f} "
        f"(95 % Wilson {total['wilson95_low']:.2f}-{total['wilson95_high']:.2f})\n")


def _write_frames(cells, folder: Path) -> None:
    from catchplan.validation.filmstrip import save_filmstrip

    for c in cells:
        for r in c.records:
            if not r.frames:
                continue
            path = folder / f"ball-D{c.D * 100:g}-seed{r.seed}.png"
            title = (f"D = {c.D * 100:g} cm, q1d = {math.degrees(r.q1d):.1f} deg, "
                     f"{'caught' if r.caught else 'not caught'} (seed {r.seed})")
            save_filmstrip(r.frames, path, title)
            note(f"wrote {path}")


def _replay(path, line_no, substeps, gui, frames_dir, fmt) -> None:
    from catchplan.validation import sweep
    from catchplan.validation.episode import run_ball

    if path is None or line_no is None:
        raise InputError("--replay FILE and --line N go together")
    p_ = Path(path)
    if not p_.exists():
        raise InputError(f"--replay {path!r} does not exist")
    lines, _ = sweep.read_log(p_)
    if line_no > len(lines):
        raise InputError(f"--line {line_no}: the log has {len(lines)} finished trials")
    line = lines[line_no - 1]
    if "setup" not in line:
        raise InputError(f"--line {line_no} of {path!r} is not a sweep trial")
    if frames_dir is not None:
        Path(frames_dir).mkdir(parents=True, exist_ok=True)
    p, trial = sweep.job_trial(sweep.job_from_line(line))
    rec = run_ball(p, trial, substeps=substeps, gui=gui, frames=frames_dir is not None)
    got = rec.to_json()
    same = got == line["record"]
    if frames_dir is not None and rec.frames:
        from catchplan.validation.filmstrip import save_filmstrip

        target = Path(frames_dir) / f"replay-line{line_no}-seed{rec.seed}.png"
        save_filmstrip(rec.frames, target, f"replay of line {line_no}: D = {rec.D * 100:g} cm, "
                       f"{'caught' if rec.caught else 'not caught'} (seed {rec.seed})")
        note(f"wrote {target}")
    note(f"line {line_no} replayed: {'the same record' if same else 'a DIFFERENT record'}")
    if fmt == "json":
        out(dumps_json({"line": line_no, "same_record": same, "cell": line["cell"],
                        "record": got}) + "\n")
    else:
        out(format_rows([got], fmt, TRIAL_COLUMNS))
