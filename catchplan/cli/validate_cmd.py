"""``catchplan validate``: seeded catches in the PyBullet simulator, judged by one rule."""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import click

from catchplan.cylinder import CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL
from catchplan.models import BALL_MODELS, DEFAULT_BALL_MODEL

from .common import (InputError, ball_simulation_request, dumps_json, envelope, format_option,
                     format_rows, frames_folder, note, out, param_options, parse_thetas,
                     simulation_models, simulation_params, target_model, trial_progress)

TRIAL_COLUMNS = ["D_cm", "seed", "caught", "q1d_deg", "q1_contact_deg", "alpha_pred_deg",
                 "alpha_meas_deg", "contact_fingers", "reason"]
CELL_COLUMNS = ["D_cm", "trials", "caught", "rate", "wilson95_low", "wilson95_high",
                "alpha_error_mean_deg", "q1_error_mean_deg"]
CYL_TRIAL_COLUMNS = ["theta_deg", "seed", "caught", "theta_meas_deg", "root_speed_rad_s",
                     "strike_dt_ms", "omega_meas_rad_s", "omega_coulomb_rad_s",
                     "theta_final_deg", "t_aligned_s", "contact_fingers", "reason"]
CYL_CELL_COLUMNS = ["theta_deg", "trials", "caught", "rate", "wilson95_low", "wilson95_high",
                    "omega_meas_mean_rad_s", "omega_error_contact_coulomb_rad_s",
                    "omega_error_contact_paper_rad_s", "strike_dt_mean_ms", "t_aligned_mean_s"]


@click.command("validate", short_help="Run seeded catches in the simulator and judge them.")
@click.option("--target", type=click.Choice(["ball", "cylinder"]), default="ball",
              show_default=True, help="What is caught.")
@click.option("--D", "d_text", default="6", show_default=True, metavar="CM",
              help="Drop offset(s) D from the hand centre, in cm: 6, 2,4,6,8 or 2:8:2.")
@click.option("--alpha", "alpha_deg", type=float, default=0.0, show_default=True,
              metavar="DEG", help="Wanted direction alpha_d after the knock, degrees.")
@click.option("--theta", "theta_text", default=None, metavar="DEG",
              help="Cylinder: axis angle(s) in the horizontal plane, degrees: 50, 0,30,50 "
                   "or 0:50:10.  [default: 50]")
@click.option("--model", type=click.Choice(simulation_models()), default=None,
              help=f"Impact model that plans the knock (ball: {', '.join(BALL_MODELS.names())}; "
                   f"default {DEFAULT_BALL_MODEL}) or the strike (cylinder: "
                   f"{', '.join(CYLINDER_MODELS.names())}; default {DEFAULT_CYLINDER_MODEL}).")
@click.option("--q1d", "q1d_deg", type=float, default=None, metavar="DEG",
              help="Knock at this root angle instead of the prediction (for controls).")
@click.option("--q1d-offset", "q1d_offset_deg", type=float, default=0.0, show_default=True,
              metavar="DEG", help="Knock at the predicted q1d plus this many degrees (controls).")
@click.option("--passive", is_flag=True,
              help="No knock: the fingers just close when the ball arrives (a control).")
@click.option("--plain", is_flag=True,
              help="Cylinder: no strikes; the open fingers close to the grasp when the "
                   "cylinder arrives (a control).")
@click.option("--open-hand", is_flag=True,
              help="Cylinder: no strikes and no close; the hand stays open (a control for "
                   "the judgement).")
@click.option("--strike-offset-ms", "offset_ms", type=float, default=0.0, show_default=True,
              metavar="MS", help="Cylinder: F2 strikes this long after F1 (a control).")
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
def command(replay_path, line_no, target, d_text, theta_text, alpha_deg, model, q1d_deg,
            q1d_offset_deg, passive, plain, open_hand, offset_ms, trials, seed, vision, noise_px, latency_ms,
            substeps, gui, frames_dir, fmt, preset, config, sets):
    """Validate predicted catches in the PyBullet simulator.

    Ball: each trial drops the ball at offset D, renders both 128x128 cameras every 1 ms tick,
    segments and triangulates the ball, and lets the visual-feedback controller knock it at
    the predicted q1d (the chosen model, given the simulator's fingertip radius and the
    effective mass read from its mass matrix); after the knock fingers R and L close (the
    middle finger stays parked). A trial is caught when, in the 0.1 s up to 0.5 s after
    the knock, the ball stays between the side fingers' bases above the palm, touches the
    hand, and moves less than 5 cm/s on average.

    Cylinder (--target cylinder --theta DEG): the 5 cm x 20 cm cylinder falls with its axis
    level at theta; vision measures its centre and axis from both images; the middle
    finger (F1) and a side finger (F2) strike it together at the speed the analytic plan
    asks for, and all three grasp (the other side finger, F3, waits open and catches the
    rotation as they close). Within 10 deg of the grasp orientation, and beyond the
    strikers' reach (60 deg), the hand closes plainly instead. Caught when, in the 0.1 s
    up to 0.5 s after the strikes, it touches the middle finger and a side finger, stays
    above the palm, moves less than 5 cm/s and lies within 10 deg of the grasp
    orientation.

    Text output: a row per trial, then a row per D (theta) with the success rate and its
    95 % Wilson interval, and the mean error of the measured against the predicted U_alpha
    (omega).

    \b
    Examples:
      catchplan validate --D 6
      catchplan validate --D 2,4,6,8 --trials 10 --format json
      catchplan validate --D 6 --q1d-offset 20 --trials 10   # a control that must fail
      catchplan validate --D 6 --passive --trials 10      # no knock
      catchplan validate --D 6 --frames figures/
      catchplan validate --target cylinder --theta 50
      catchplan validate --target cylinder --theta 0:50:10 --trials 10
      catchplan validate --target cylinder --theta 50 --plain --trials 10   # control
    """
    if gui and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                         or os.environ.get("WAYLAND_DISPLAY")):
        # pybullet's GUI ends the whole process when it finds no X server
        raise InputError("--gui needs a display, and DISPLAY is not set")
    if replay_path is not None or line_no is not None:
        _replay(replay_path, line_no, substeps, gui, frames_dir, fmt)
        return
    if target == "cylinder":
        _validate_cylinder(theta_text, model, trials, seed, vision, noise_px, latency_ms,
                           substeps, gui, frames_dir, fmt, preset, config, sets, plain,
                           open_hand, offset_ms, dict(q1d=q1d_deg, q1d_offset=q1d_offset_deg,
                                           passive=passive, alpha=alpha_deg))
        return
    if theta_text is not None or plain or open_hand or offset_ms:
        raise InputError("--theta, --plain, --open-hand and --strike-offset-ms are for "
                         "--target cylinder")
    model = target_model("ball", model)
    Ds = ball_simulation_request(d_text, alpha_deg)
    if q1d_deg is not None and (not math.isfinite(q1d_deg) or abs(q1d_deg) > 150.0):
        raise InputError(f"--q1d={q1d_deg:g} is out of range; valid range [-150, 150] deg")
    if not math.isfinite(q1d_offset_deg) or abs(q1d_offset_deg) > 90.0:
        raise InputError(f"--q1d-offset={q1d_offset_deg:g} is out of range; valid range [-90, 90] deg")
    if passive and (q1d_deg is not None or q1d_offset_deg != 0.0):
        raise InputError("--q1d/--q1d-offset and --passive exclude each other (a passive catch "
                         "has no knock)")
    p = simulation_params(preset, config, sets, noise_px, latency_ms)
    frames_folder(frames_dir)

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

    cells = run_cells(p, [D / 100 for D in Ds], trials, seed, make, progress=trial_progress,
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
    frames_folder(frames_dir)
    job = sweep.job_from_line(line)
    p, trial = sweep.job_trial(job)
    cyl = job.target == "cylinder"
    if cyl:
        from catchplan.validation.cylinder_episode import run_cylinder as run_one
    else:
        run_one = run_ball
    rec = run_one(p, trial, substeps=substeps, gui=gui, frames=frames_dir is not None)
    got = rec.to_json()
    same = got == line["record"]
    if frames_dir is not None and rec.frames:
        from catchplan.validation.filmstrip import save_filmstrip

        target = Path(frames_dir) / f"replay-line{line_no}-seed{rec.seed}.png"
        where = f"theta = {math.degrees(rec.theta):g} deg" if cyl else f"D = {rec.D * 100:g} cm"
        save_filmstrip(rec.frames, target, f"replay of line {line_no}: {where}, "
                       f"{'caught' if rec.caught else 'not caught'} (seed {rec.seed})")
        note(f"wrote {target}")
    note(f"line {line_no} replayed: {'the same record' if same else 'a DIFFERENT record'}")
    if fmt == "json":
        out(dumps_json({"line": line_no, "same_record": same, "cell": line["cell"],
                        "record": got}) + "\n")
    elif cyl:
        got = {**got, "omega_coulomb_rad_s": (got["omega_pred_rad_s"] or {}).get("coulomb")}
        out(format_rows([got], fmt, CYL_TRIAL_COLUMNS))
    else:
        out(format_rows([got], fmt, TRIAL_COLUMNS))


def _validate_cylinder(theta_text, model, trials, seed, vision, noise_px, latency_ms, substeps,
                       gui, frames_dir, fmt, preset, config, sets, plain, open_hand, offset_ms,
                       ball_flags):
    ctx = click.get_current_context()
    if ctx.get_parameter_source("d_text") != click.core.ParameterSource.DEFAULT:
        raise InputError("--D is the ball's drop offset; the cylinder falls over the catch "
                         "centre (use --set drop.scatter=... for offsets)")
    if (ball_flags["q1d"] is not None or ball_flags["q1d_offset"] or ball_flags["passive"]
            or ball_flags["alpha"]):
        raise InputError("--alpha, --q1d, --q1d-offset and --passive are for --target ball "
                         "(the cylinder's controls are --plain and --strike-offset-ms)")
    model = target_model("cylinder", model)
    thetas = parse_thetas(theta_text, "50")
    if not math.isfinite(offset_ms) or abs(offset_ms) > 50.0:
        raise InputError(f"--strike-offset-ms={offset_ms:g} is out of range; valid range "
                         f"[-50, 50] ms")
    if (plain or open_hand) and offset_ms:
        raise InputError("--plain/--open-hand and --strike-offset-ms exclude each other (they "
                         "have no strikes)")
    if plain and open_hand:
        raise InputError("--plain and --open-hand exclude each other (close, or stay open)")
    p = simulation_params(preset, config, sets, noise_px, latency_ms)
    frames_folder(frames_dir)

    from catchplan.validation.cylinder_episode import RULE, CylinderTrial
    from catchplan.validation.run import overall, run_cylinder_cells

    def make(th, s):
        return CylinderTrial(theta=th, model=model, strike=not (plain or open_hand),
                             close=not open_hand, offset=offset_ms * 1e-3, vision=vision, seed=s)

    what = "plain close" if plain else ("open hand" if open_hand else f"strike ({model})")
    if offset_ms:
        what += f", F2 {offset_ms:+g} ms"
    cells = run_cylinder_cells(p, [math.radians(t) for t in thetas], trials, seed, make,
                               progress=trial_progress, substeps=substeps, gui=gui,
                               frames=frames_dir is not None)
    if frames_dir is not None:
        from catchplan.validation.filmstrip import save_filmstrip

        for c in cells:
            for r in c.records:
                if r.frames:
                    path = Path(frames_dir) / f"cylinder-theta{math.degrees(c.theta):g}-seed{r.seed}.png"
                    title = (f"theta = {math.degrees(c.theta):g} deg, "
                             f"{what}, "
                             f"{'caught' if r.caught else 'not caught'} (seed {r.seed})")
                    save_filmstrip(r.frames, path, title)
                    note(f"wrote {path}")
    records = [r.to_json() for c in cells for r in c.records]
    summaries = [c.summary() for c in cells]
    total = overall(cells)
    if fmt == "json":
        doc = envelope(model, p, rule=RULE, target="cylinder", vision=vision, plain=plain,
                       open_hand=open_hand, strike_offset_ms=offset_ms, seed=seed, summary=total, cells=summaries,
                       records=records)
        out(dumps_json(doc) + "\n")
        return
    rows = [{**r, "omega_coulomb_rad_s": (r["omega_pred_rad_s"] or {}).get("coulomb")}
            for r in records]
    if fmt == "csv":
        out(format_rows(rows, "csv", CYL_TRIAL_COLUMNS + ["t_strike_s", "effective_mass_kg"]))
        return
    out(format_rows(rows, "text", CYL_TRIAL_COLUMNS,
                    header=f"cylinder catch, {what}, vision {vision}; rule: {RULE}"))
    out("\n" + format_rows(summaries, "text", CYL_CELL_COLUMNS, header="per theta"))
    out(f"# all: {total['caught']}/{total['trials']} caught, rate {total['rate']:.2f} "
        f"(95 % Wilson {total['wilson95_low']:.2f}-{total['wilson95_high']:.2f})\n")
