"""Figures, each a ``fig_*`` function that returns a :class:`matplotlib.figure.Figure`
(no pyplot state); :func:`save` writes one atomically in the format its extension names.
The figures draw data computed elsewhere: the analytic curves by
:mod:`catchplan.ball.curves` and :mod:`catchplan.cylinder.curves`, the simulator's by its
records; a figure evaluates no model. One house style (:mod:`catchplan.outputs.figstyle`).

* :func:`fig_alpha_q1` -- the paper's Fig. 6, U_alpha against q1 for each D, per model;
* :func:`fig_q1d_D` -- q1d against D for chosen alpha_d;
* :func:`fig_geometry` -- the paper's Fig. 5 for one knock, to scale;
* :func:`fig_trajectory` -- the predicted flight after the knock against the far finger;
* :func:`fig_sensitivity` -- how far q1d moves when each parameter is 10 % off;
* :func:`fig_omega_theta` -- the cylinder's omega per unit impulse against theta, per model;
* :func:`fig_omega_sim` -- the cylinder's measured omega against every model's;
* :func:`fig_success_map` -- a sweep's catch rate over its two varied quantities;
* :func:`fig_tip_state` -- a ball model's error at the knocks against the tip joint's state.

The model lists come from the registries (:data:`catchplan.ball.BALL_MODELS`,
:data:`catchplan.cylinder.CYLINDER_MODELS`).
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import ball
from ..ball import BALL_MODELS, curves
from ..errors import CatchplanError
from ..io import atomic_path
from ..kinematics import finger_points, joint_point
from .figstyle import GREY, SYMBOL, colour, footer, styled
from ..params import Params

FORMATS = ("png", "svg", "pdf")


def _figure(w: float, h: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def save(fig, path: str | Path, dpi: int = 150) -> Path:
    """Save ``fig`` to ``path`` (png, svg or pdf by extension), atomically."""
    path = Path(path)
    ext = path.suffix.lower().lstrip(".")
    if ext not in FORMATS:
        raise CatchplanError(f"figure file {str(path)!r}: unknown format {ext!r}; "
                             f"use one of {', '.join('.' + f for f in FORMATS)}")
    if not path.parent.exists():
        raise CatchplanError(f"figure file {str(path)!r}: folder {str(path.parent)!r} does not exist")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=ext, dpi=dpi, metadata=_metadata(ext))
    return path


def _metadata(ext: str) -> dict:
    # fixed metadata keep committed figures byte-stable across runs
    if ext == "png":
        return {"Software": None}
    if ext == "svg":
        return {"Date": None}
    if ext == "pdf":
        return {"CreationDate": None, "ModDate": None}
    return {}


def _caption(p: Params) -> str:
    f, c = p.finger, p.contact
    tip = "point" if f.tip_radius == 0 else f"{f.tip_radius * 1000:g} mm"
    mass = "rigid" if math.isinf(f.effective_mass) else f"{f.effective_mass * 1000:g} g"
    sim = "" if f.tip_radius == p.hand.link_radius else " (not the simulated hand's)"
    chain = [n for n, m in BALL_MODELS.items() if getattr(m, "finger_dynamics", "") == "chain"]
    scalar = [n for n in BALL_MODELS.names() if n not in chain]
    return (f"preset {p.preset}: $L_1$ {f.l1 * 1000:g} mm, $L_2$ {f.l2 * 1000:g} mm, base "
            f"{f.base * 1000:.2f} mm, $e$ {c.e:.3g}, $\\mu$ {c.mu:.3g}, $k$ "
            f"{p.ball.inertia_ratio:.3g}, fingertip {tip}{sim}; finger mass: {', '.join(chain)} "
            f"the hand's chain (hand.*), {', '.join(scalar)} {mass} "
            f"(finger.effective_mass); drop {p.drop.height:g} m")


#: The paper's printed q1d at alpha_d = 0 (sec. III-D): (D [m], q1d [deg]), computed with
#: its model and a point fingertip.
PAPER_Q1D = ((0.04, -37.4), (0.06, -54.7))


@styled
def fig_alpha_q1(data: curves.AlphaCurves,
                 measured: Sequence[tuple[float, float, float]] = (), measured_label: str = ""):
    r"""Fig. 6 (:func:`catchplan.ball.curves.alpha_curves`): :math:`U_\alpha` [deg] against
    :math:`q_1` [deg] for each D, one panel per model, with the q1d for the data's
    ``alpha_d`` marked and labelled; ``measured`` knocks -- (D [m], q1 at the contact
    [deg], measured :math:`U_\alpha` [deg]), a referee's -- as points in their D's colour
    on every panel (``measured_label`` names them), and on the ``paper`` panel the paper's
    printed q1d (:data:`PAPER_Q1D`)."""
    p, alpha_d, models = data.p, data.alpha_d, data.models
    fig = _figure(4.4 * len(models), 4.2)
    axes = fig.subplots(1, len(models), sharey=True, squeeze=False)[0]
    colours = {D: colour(i) for i, D in enumerate(data.Ds)}
    for ax, model in zip(axes, models):
        for c in data.curves[model]:
            _alpha_curve(ax, c, alpha_d, colours[c.D])
        _measured_knocks(ax, measured, colours, measured_label)
        if model == "paper" and alpha_d == 0.0:
            ax.plot([q for _, q in PAPER_Q1D], [0.0] * len(PAPER_Q1D), "*", ms=10, mfc="none",
                    color="k", label="paper's printed $q_{1d}$ (its point fingertip)")
        ax.axhline(math.degrees(alpha_d), color=GREY, lw=0.8, ls="--")
        ax.set_title(f"model {model}" + (" (default)" if model == ball.DEFAULT_BALL_MODEL else ""))
        ax.set_xlabel(f"{SYMBOL['q1']} at the contact [deg]")
        ax.set_ylim(-90, 90)
    axes[0].set_ylabel(f"{SYMBOL['U_alpha']}, direction of the ball after the knock [deg]")
    _shared_legend(fig, axes)
    fig.suptitle(rf"$U_\alpha$ against $q_1$ (paper Fig. 6); $q_{{1d}}$ for "
                 rf"$\alpha_d$ = {math.degrees(alpha_d):g}° marked")
    footer(fig, _caption(p))
    return fig


def _alpha_curve(ax, c: curves.AlphaCurve, alpha_d: float, col: str) -> None:
    """One D's U_alpha along each run of valid contact, and its q1d at ``alpha_d``."""
    for j, (q1, a) in enumerate(c.runs):
        ax.plot(q1, a, color=col, lw=1.3, label=f"$D$ = {c.D * 100:g} cm" if j == 0 else None)
    if math.isfinite(c.q1d_deg):
        qd = c.q1d_deg
        ax.plot([qd], [math.degrees(alpha_d)], "o", color=col, ms=4)
        ax.annotate(f"{qd:.1f}°", (qd, math.degrees(alpha_d)), xytext=(4, -11),
                    textcoords="offset points", color=col, fontsize=7)


def _measured_knocks(ax, measured, colours: Mapping[float, str], label: str) -> None:
    """The measured knocks whose D the figure draws, as points in that D's colour."""
    first = True
    for D, q1, a in measured:
        col = next((c for d, c in colours.items() if abs(d - D) < 1e-9), None)
        if col is None:
            continue
        ax.plot([q1], [a], "D", ms=3.5, mfc=col, mec="k", mew=0.5, zorder=4,
                label=(label or "measured knock") if first else None)
        first = False


#: Line styles that tell models apart in one axes, distinct to the eye in the order used.
LINE_STYLES = ("-", "--", ":", "-.", (0, (6, 2, 1, 2, 1, 2)), (0, (1, 1)), (0, (10, 3)))


@styled
def fig_q1d_D(data: curves.Q1dCurves):
    """q1d [deg] against D [cm] (:func:`catchplan.ball.curves.q1d_curves`): a colour per
    alpha_d, a line style per model, each told apart in its own legend."""
    from matplotlib.lines import Line2D

    p, alphas, Ds, models = data.p, data.alphas, data.Ds, list(data.q1d)
    fig = _figure(7.6, 4.4)
    ax = fig.subplots()
    for mi, model in enumerate(models):
        for ai, q in enumerate(data.q1d[model]):
            ax.plot(Ds * 100, np.degrees(q), ls=_style(mi), color=colour(ai), lw=1.3)
    ax.set_xlabel(f"{SYMBOL['D']}, drop offset from the hand centre [cm]")
    ax.set_ylabel(f"{SYMBOL['q1d']} [deg]")
    ax.grid(True, lw=0.3)
    by_model = [Line2D([], [], ls=_style(mi), color="0.2", lw=1.3, label=m)
                for mi, m in enumerate(models)]
    by_alpha = [Line2D([], [], color=colour(ai), lw=3, label=f"{math.degrees(a):g}°")
                for ai, a in enumerate(alphas)]
    fig.legend(handles=by_model, title="model", fontsize=8, title_fontsize=8,
               loc="outside right upper")
    fig.legend(handles=by_alpha, title=SYMBOL["alpha_d"], fontsize=8, title_fontsize=8,
               loc="outside right lower")
    ax.set_title(f"{SYMBOL['q1d']} against {SYMBOL['D']}: a colour per {SYMBOL['alpha_d']}, "
                 f"a line style per model")
    footer(fig, _caption(p))
    return fig


def _style(i: int):
    """The i-th model's line style (:data:`LINE_STYLES`, repeating after the seventh)."""
    return LINE_STYLES[i % len(LINE_STYLES)]


@styled
def fig_geometry(data: curves.Knocks, scale: float = 0.01):
    """Fig. 5 for one case (:func:`catchplan.ball.curves.knocks`), to scale: finger, ball,
    contact normal, Sigma_C, u, v and every model's u'.

    Velocities are drawn as arrows of ``scale`` metres per m/s.
    """
    p, D, q1, ks = data.p, data.D, data.q1, dict(data.by_model)
    k0 = next(iter(ks.values()))
    fig = _figure(7.0, 7.0)
    ax = fig.subplots()
    pts = _draw_knock_scene(ax, p, D, q1, k0)
    _draw_knock_velocities(ax, p, k0, ks, scale, pts)
    mm = 1000.0
    allp = np.array(pts) * mm
    pad = 8.0
    ax.set_xlim(allp[:, 0].min() - pad, allp[:, 0].max() + pad)
    ax.set_ylim(allp[:, 1].min() - pad, allp[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3)
    ax.set_xlabel("$X$ [mm], toward the hand centre")
    ax.set_ylabel("$Y$ [mm], up")
    fig.legend(fontsize=7, loc="outside right upper")
    ax.set_title(f"Knock geometry (paper Fig. 5): $D$ = {D * 100:g} cm, $q_1$ = "
                 f"{math.degrees(q1):g}°, $\\theta$ = {math.degrees(float(k0.theta)):.1f}°")
    footer(fig, f"arrows {scale * 1000:g} mm per m/s. {_caption(p)}")
    return fig


def _draw_knock_scene(ax, p: Params, D: float, q1: float, k0) -> list:
    """The finger, the hand centre, the ball and Sigma_C at the contact; the points drawn."""
    f = p.finger
    mm = 1000.0
    root = np.array([-f.base, 0.0])
    joint = root + np.array(joint_point(q1, f.l1))
    tip = np.array([float(k0.tip_x), float(k0.tip_y)])
    ax.plot(*(np.array([root, joint, tip]).T * mm), "-", color="0.25", lw=4, solid_capstyle="round",
            label="knocking finger ($q_2$ = 90°)")
    ax.plot(*(root * mm), "s", color="0.25", ms=8)
    ax.plot(0, 0, "+", color="k", ms=12)
    ax.annotate("hand centre", (0, 0), xytext=(4, -12), textcoords="offset points", fontsize=8)
    if f.tip_radius > 0:
        ax.add_patch(_circle(tip * mm, f.tip_radius * mm, fc="0.5", ec="0.25"))
    centre = np.array([-D, float(k0.ball_y)])
    ax.add_patch(_circle(centre * mm, p.ball.radius * mm, fc=colour(4), ec=colour(1), alpha=0.45))
    ax.axvline(-D * mm, color=colour(1), lw=0.6, ls=":")
    th = float(k0.theta)
    n = np.array([math.sin(th), math.cos(th)])
    xc = np.array([math.cos(th), -math.sin(th)])
    cpt = tip + f.tip_radius * n
    L = 0.02
    for vec, lab in ((xc, r"$x_C$"), (n, r"$y_C = n$")):
        ax.annotate("", cpt * mm + vec * L * mm, cpt * mm,
                    arrowprops=dict(arrowstyle="->", color="0.4", lw=1))
        # the label beyond the arrow's head, on a white ground (arrows cross the scene)
        ax.annotate(lab, cpt * mm + vec * L * 1.3 * mm, fontsize=8, color="0.2",
                    ha="center", va="center",
                    bbox=dict(boxstyle="round,pad=0.15", fc="w", ec="none", alpha=0.85))
    return [root, joint, tip, centre - p.ball.radius, centre + p.ball.radius, np.zeros(2)]


def _draw_knock_velocities(ax, p: Params, k0, ks: dict, scale: float, pts: list) -> None:
    """u, v and every model's u' as arrows of ``scale`` m per m/s; their ends join ``pts``."""
    mm = 1000.0
    tip = np.array([float(k0.tip_x), float(k0.tip_y)])
    centre = np.array([-float(k0.D), float(k0.ball_y)])

    def arrow(start, vec, colour, label):
        end = start + vec * scale
        pts.append(end)
        ax.annotate("", end * mm, start * mm, arrowprops=dict(arrowstyle="-|>", color=colour, lw=1.6))
        ax.plot([], [], color=colour, lw=1.6, label=label)

    arrow(centre, np.array([0.0, -p.drop.speed]), colour(0), f"$u$, ball before ({p.drop.speed:.2f} m/s)")
    v = np.array([float(k0.v_x), float(k0.v_y)])
    arrow(tip, v, "0.1", f"$v$, fingertip ({np.hypot(*v):.2f} m/s)")
    for i, (m, k) in enumerate(ks.items()):
        u = np.array([float(k.u_out_x), float(k.u_out_y)])
        arrow(centre, u, colour(i + 2),
              f"$u'$ ({m}): $U_\\alpha$ = {math.degrees(float(k.alpha)):.1f}°, {np.hypot(*u):.2f} m/s")


def _circle(c, r, **kw):
    from matplotlib.patches import Circle

    return Circle(tuple(c), r, **kw)


@styled
def fig_omega_sim(records: Sequence[dict], title: str = "", in_step_ms: float = 1.0,
                  highlight: str | None = None, band: float = 0.10):
    r"""Per strike, each cylinder model's predicted :math:`\omega` against the one measured
    in the simulator right after the strikes (the same strike: the measured tip velocities,
    :math:`\theta` and fall), from JSON trial records (``omega_meas_rad_s``,
    ``omega_at_contact_rad_s``, ``strike_dt_ms``). The diagonal is a perfect model; the
    band is ``band`` (10 %) of the measured :math:`\omega` either side of it. ``highlight``
    (default: the default model) is drawn in colour, filled where F1 and F2 struck within
    ``in_step_ms`` of each other and open where they did not; the other models small and
    light. The legend counts the in-step strikes each model puts within the band. Trials
    without a strike are left out."""
    from ..cylinder import DEFAULT_CYLINDER_MODEL

    highlight = highlight or DEFAULT_CYLINDER_MODEL
    rows = [r for r in records
            if r.get("omega_meas_rad_s") is not None and r.get("omega_at_contact_rad_s")]
    if not rows:
        raise CatchplanError("no trial with a strike in the records")
    meas = np.array([r["omega_meas_rad_s"] for r in rows])
    step = np.array([r.get("strike_dt_ms") is not None and abs(r["strike_dt_ms"]) <= in_step_ms
                     for r in rows])
    names = sorted({k for r in rows for k in r["omega_at_contact_rad_s"]},
                   key=lambda n: (n == highlight, n))
    fig = _figure(8.8, 5.2)
    ax = fig.subplots()
    hi = float(np.nanmax(np.abs(meas[step]))) * 1.15 if step.any() else float(np.nanmax(meas))
    line = np.array([0.0, hi])
    ax.fill_between(line, line * (1 - band), line * (1 + band), color="0.9", zorder=0,
                    label=f"within {band * 100:g} % of the measured $\\omega$")
    ax.plot(line, line, color=GREY, lw=0.8)
    for i, name in enumerate(names):
        pred = np.array([_num(r["omega_at_contact_rad_s"].get(name)) for r in rows])
        ok = step & np.isfinite(pred)
        within = int(np.sum(np.abs(pred[ok] - meas[ok]) <= band * np.abs(meas[ok])))
        text = f"{name}: {within} of {int(ok.sum())} in-step strikes within {band * 100:g} %"
        if name == highlight:
            ax.scatter(meas[ok], pred[ok], s=22, color=colour(0), zorder=4,
                       label=f"{text} (default)")
            out = ~step & np.isfinite(pred)
            ax.scatter(meas[out], pred[out], s=22, facecolors="none", edgecolors=colour(0),
                       zorder=4, label=f"{name}, strikes more than {in_step_ms:g} ms apart")
        else:
            ax.scatter(meas[ok], pred[ok], s=7, color=colour(i + 1), alpha=0.55, zorder=3,
                       label=text)
    ax.set_xlim(0.0, hi)
    ax.set_ylim(0.0, hi)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$\omega$ measured after the strikes [rad/s], toward the grasp")
    ax.set_ylabel(r"$\omega$ predicted for the same strike [rad/s]")
    fig.legend(fontsize=6.5, loc="outside right upper")
    ax.set_title(title or r"Cylinder: each model's $\omega$ against the measured, per strike")
    footer(fig, f"{len(rows)} strikes at |$\\theta$| = "
                f"{min(abs(r['theta_deg']) for r in rows):g}-"
                f"{max(abs(r['theta_deg']) for r in rows):g}°; in step: F1's and F2's first "
                f"touches within {in_step_ms:g} ms")
    return fig


def _num(x) -> float:
    return math.nan if x is None else float(x)


def _draw_clipped(ax, x, y, lim) -> None:
    """Points beyond the axis: a triangle at the edge, the value beside it."""
    for xi, yi in zip(x, y):
        edge = lim[1] if yi > lim[1] else lim[0]
        ax.plot([xi], [edge], "^" if yi > lim[1] else "v", color="0.4", ms=6, zorder=4,
                clip_on=False)
        ax.annotate(f"{yi:.0f}", (xi, edge), xytext=(5, -10 if yi > lim[1] else 4),
                    textcoords="offset points", fontsize=6, color="0.3")


@styled
def fig_omega_theta(data):
    """omega per unit impulse [rad/s per N s] against theta [deg] under every cylinder model
    (:func:`catchplan.cylinder.curves.omega_per_impulse`); a model whose omega/P depends on
    mu (``coulomb``) once per friction coefficient."""
    from .. import cylinder

    p, thetas, mus = data.p, data.thetas, data.mus
    fig = _figure(6.8, 4.6)
    ax = fig.subplots()
    deg = np.degrees(thetas)
    for i, (name, values) in enumerate(data.plain):
        ax.plot(deg, values, color=colour(i), label=name)
    # the friction models: a colour per mu, a line style per model (models with the same
    # curves share their lines and their label)
    styles = ("--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)))
    for j, (names, curves_) in enumerate(data.friction):
        for k, (mu, curve) in enumerate(zip(mus, curves_)):
            ax.plot(deg, curve, ls=styles[j % len(styles)], color=colour(len(data.plain) + k),
                    label=f"{' = '.join(names)}, $\\mu$ = {mu:g}")
    if data.off:
        ax.axvspan(math.degrees(min(data.off)), deg.max(), color="0.85", zorder=0,
                   label="fingers' lines miss the cylinder's side")
    ax.set_xlabel(r"$\theta$, axis angle from the F1-F2 line [deg]")
    ax.set_ylabel(r"$\omega$ per unit impulse of each finger [rad s$^{-1}$ / N s]")
    ax.legend(fontsize=7)
    c = p.cylinder
    ax.set_title(r"Cylinder strike by F1 and F2: $\omega$ per unit impulse (eq 14-15 and the "
                 "true contacts)")
    footer(fig, f"cylinder radius {c.radius * 1000:g} mm, length {c.length * 1000:g} mm, mass "
                f"{c.mass * 1000:.1f} g, $e$ {c.e:g}; F1-F2 interval "
                f"{p.hand.finger_interval * 1000:g} mm, fingertip {p.finger.tip_radius * 1000:g} "
                f"mm; friction models: tips at {cylinder.tip_speed_max(p):.2f} m/s, the cylinder "
                f"falling at {p.drop.speed:.2f} m/s")
    return fig


def _finger_points(root_x: float, q1: float, q2: float, l1: float, l2: float, side: float):
    """Root, middle joint and tip of a planar finger (eq 11); ``side`` -1 mirrors it."""
    pts = finger_points(q1, q2, l1, l2)
    return np.array([root_x, 0.0]) + pts * np.array([side, 1.0])


@styled
def fig_trajectory(data: curves.Flights, wait: tuple[float, float] = (0.0, 0.0),
                   closed: tuple[float, float] = (0.0, math.pi / 2)):
    """The predicted flight of the ball after the knock at each reachable alpha_d
    (:func:`catchplan.ball.curves.flights`: free fall from the contact, dots at its
    times), against the far finger: where it waits (``wait`` = (q1, q2) [rad]), the disc
    it can reach, and the closed posture of both fingers (``closed``), so a designer sees
    which alpha_d can be caught at all."""
    p, D, model, duration, dt = data.p, data.D, data.model, data.duration, data.dt
    f = p.finger
    fig = _figure(7.0, 6.0)
    ax = fig.subplots()
    mm = 1000.0
    reach = f.l1 + f.l2 + f.tip_radius
    _draw_far_finger(ax, p, reach, wait, closed)
    for fl in data.flights:
        _draw_flight(ax, p, fl, colour(fl.index))
    ax.set_xlim((-f.base - reach) * mm, (f.base + reach) * mm)
    ax.set_ylim(-10, (reach + 0.09) * mm)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3)
    ax.set_xlabel("$X$ [mm], toward the hand centre")
    ax.set_ylabel("$Y$ [mm], up (palm at 0)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"Flight after the knock, $D$ = {D * 100:g} cm, model {model}")
    footer(fig, f"the ball's centre, dots every {dt * 1000:g} ms for {duration * 1000:g} ms. "
                f"{_caption(p)}")
    return fig


def _draw_far_finger(ax, p: Params, reach: float, wait, closed) -> None:
    """The far finger's reach, where it waits, and both fingers' closed posture."""
    f = p.finger
    mm = 1000.0
    th = np.linspace(0, math.pi, 100)
    ax.plot((f.base + reach * np.cos(th)) * mm, reach * np.sin(th) * mm, ":", color="0.5",
            lw=1, label="far finger's reach")
    wait_pts = _finger_points(f.base, wait[0], wait[1], f.l1, f.l2, -1.0)
    ax.plot(*(wait_pts.T * mm), "-", color="0.35", lw=4, solid_capstyle="round",
            label=f"far finger waiting ($q_1$ {math.degrees(wait[0]):.0f}°, "
                  f"$q_2$ {math.degrees(wait[1]):.0f}°)")
    for side, x in ((1.0, -f.base), (-1.0, f.base)):
        pts = _finger_points(x, closed[0], closed[1], f.l1, f.l2, side)
        ax.plot(*(pts.T * mm), "-", color="0.75", lw=3, solid_capstyle="round",
                label="closed posture" if side > 0 else None)
    ax.axhline(0, color="0.3", lw=2)


def _draw_flight(ax, p: Params, fl: curves.Flight, c: str) -> None:
    """The knock toward ``fl.alpha_d`` and the ball's free flight after it."""
    f, R, mm = p.finger, p.ball.radius, 1000.0
    ax.plot(fl.x * mm, fl.y * mm, "-", color=c, lw=1.2,
            label=f"$\\alpha_d$ {math.degrees(fl.alpha_d):.0f}°: $q_{{1d}}$ "
                  f"{math.degrees(fl.q1d):.1f}°, {math.hypot(fl.ux, fl.uy):.2f} m/s")
    ax.plot(fl.x * mm, fl.y * mm, ".", color=c, ms=3)
    ax.add_patch(_circle((fl.x0 * mm, fl.y0 * mm), R * mm, fc="none", ec=c, lw=0.8, ls="--"))
    knock_pts = _finger_points(-f.base, fl.q1d, math.pi / 2, f.l1, f.l2, 1.0)
    ax.plot(*(knock_pts.T * mm), "-", color=c, lw=2, alpha=0.5)


@styled
def fig_success_map(cells: Sequence[dict], axis, y_key: str, y_default: float | None = None,
                    title: str = "", y_label: str = "", y_scale: float = 1.0):
    """Catch rate as a heat map over the target's ``axis`` (a
    :class:`catchplan.targets.Axis`: D [cm] for the ball, theta [deg] for the cylinder) (x)
    and ``y_key`` (y; ``y_label`` names it with its unit, ``y_scale`` converts the values
    to that unit), one square per cell with k/n caught and the 95 % Wilson interval, in a
    colour-blind-safe map (cividis); a cell whose trials could not be simulated (out of
    reach) is hatched grey, not counted as failed. The paper's range (``axis.paper``) and
    ``y_default`` (the preset's value) are marked."""
    fig = _figure(7.4, 5.0)
    ax = fig.subplots()
    im = _map_axes(ax, cells, axis, y_key, y_default, y_label, y_scale)
    fig.colorbar(im, ax=ax, label="catch rate (reachable trials)")
    ax.set_title(_map_title(axis, y_key, y_default, title, 110), fontsize=7)
    return fig


def fig_success_maps(panels: Sequence[tuple[str, Sequence[dict]]], axis, y_key: str,
                     y_default: float | None = None, title: str = "", y_label: str = "",
                     y_scale: float = 1.0):
    """:func:`fig_success_map` side by side, one panel per ``(label, cells)`` of
    ``panels`` (a log's cells at each value of a further varied key), one colour scale."""
    columns = max(len({float(c[axis.key]) for c in cells}) for _, cells in panels)
    wide = columns > 8  # a wide map's panels stack, each the figure's width
    width = max(4.4, 0.62 * columns)
    fig = (_figure(3.0 + width, 1.2 + 3.4 * len(panels)) if wide else
           _figure(3.0 + width * len(panels), 5.4))
    axes = np.atleast_1d(fig.subplots(len(panels), 1) if wide else fig.subplots(1, len(panels)))
    im = None
    for k, (ax, (label, cells)) in enumerate(zip(axes, panels)):
        im = _map_axes(ax, cells, axis, y_key, y_default, y_label, y_scale)
        ax.set_title(label, fontsize=8)
        ax.set_ylabel(_wrap(y_label or y_key or "", 40) if k == 0 or wide else "")
        if wide and k < len(panels) - 1:
            ax.set_xlabel("")
    fig.colorbar(im, ax=list(axes), label="catch rate (reachable trials)")
    fig.suptitle(_map_title(axis, y_key, y_default, title, int(40 * len(panels) + 30)),
                 fontsize=8)
    return fig


def _map_title(axis, y_key: str, y_default, title: str, width: int) -> str:
    paper, unit = axis.paper, axis.unit
    what = axis.label.split(" ")[0]
    return _wrap((title or f"Catch rate over {what} and {y_key}")
                 + f"\nbold: the paper's {what} ({paper[0]:g}-{paper[1]:g} {unit})"
                 + (" and the preset's value (framed row)" if y_default is not None else "")
                 + "; each cell: caught/trials, 95 % Wilson interval; hatched: out of "
                   "reach", width)


def _map_axes(ax, cells: Sequence[dict], axis, y_key: str, y_default, y_label: str,
              y_scale: float):
    """One success map drawn on ``ax`` (:func:`fig_success_map`); its image."""
    x_key, x_label, paper = axis.key, axis.label, axis.paper
    Ds = sorted({float(c[x_key]) for c in cells})
    ys = sorted({float(c[y_key]) for c in cells}) if y_key else [0.0]
    grid = np.full((len(ys), len(Ds)), np.nan)
    by: dict[tuple[int, int], dict] = {}
    for c in cells:
        i = ys.index(float(c[y_key])) if y_key else 0
        j = Ds.index(float(c[x_key]))
        grid[i, j] = c["rate"]
        by[(i, j)] = c
    im = ax.imshow(grid, origin="lower", cmap="cividis", vmin=0.0, vmax=1.0, aspect="auto",
                   extent=(-0.5, len(Ds) - 0.5, -0.5, len(ys) - 0.5))
    ax.grid(False)
    for (i, j), c in by.items():
        _map_cell(ax, i, j, c)
    ax.set_xticks(range(len(Ds)), [f"{d:g}" for d in Ds])
    ax.set_yticks(range(len(ys)), [f"{y * y_scale:g}" for y in ys])
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label or y_key or "")
    # the paper's conditions, and the preset's value, in bold
    for j, lab in enumerate(ax.get_xticklabels()):
        if paper[0] <= abs(Ds[j]) <= paper[1]:
            lab.set_fontweight("bold")
    if y_default is not None and ys:
        k = int(np.argmin([abs(y - y_default) for y in ys]))
        ax.get_yticklabels()[k].set_fontweight("bold")
        ax.add_patch(_rect((-0.5, k - 0.5), len(Ds), 1.0))
    return im


def _map_cell(ax, i: int, j: int, c: dict) -> None:
    """One cell's text, or its hatching where none of its trials could be simulated."""
    from matplotlib.patches import Rectangle

    n = int(c["trials"]) - int(c.get("unreachable", 0))
    if n <= 0:
        ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1.0, 1.0, fc="0.85", ec="0.6", hatch="///",
                               lw=0.0))
        ax.text(j, i, "out of\nreach", ha="center", va="center", fontsize=6, color="0.3")
        return
    light = c["rate"] > 0.6  # cividis is light at the top
    ax.text(j, i, f"{int(c['caught'])}/{n}\n{c['wilson95_low']:.2f}-{c['wilson95_high']:.2f}",
            ha="center", va="center", fontsize=6, color="k" if light else "w")


def _rect(xy, w, h):
    from matplotlib.patches import Rectangle

    return Rectangle(xy, w, h, fill=False, ec="k", lw=1.2)


@styled
def fig_sensitivity(data: curves.Sensitivities, rel: float = 0.1, length_step: float = 1e-3):
    """How far q1d moves, per D, when each parameter is off (linearised: dq1d/dp times the
    error, :func:`catchplan.ball.curves.sensitivities`), against the q1 window that keeps
    U_alpha within +-1 deg (a band: a bar outside it is an error the catch cannot afford).
    Two panels with one meaning each: the lengths per ``length_step`` (1 mm) of error,
    every other parameter per ``rel`` (10 %) of its value; a parameter at infinity (a
    rigid finger) has no first-order effect and is named in the caption instead."""
    from ..ball import sensitivity as sens

    p, alpha_d, model, rows = data.p, data.alpha_d, data.model, dict(data.rows)
    first = next(iter(rows.values()))
    lengths = [r.key for r in first.rows if r.unit == "m" and r.key.startswith("finger.")]
    others = [r.key for r in first.rows if r.key not in lengths and math.isfinite(r.value)
              and r.value != 0.0]
    skipped = [r.key for r in first.rows if r.key not in lengths and r.key not in others]
    fig = _figure(8.4, 4.4)
    axes = fig.subplots(1, 2, gridspec_kw={"width_ratios": [len(lengths), len(others)]})
    hw = min(math.degrees(s.window_width) / 2 for s in rows.values())
    _sensitivity_panel(axes[0], rows, lengths, lambda r: math.degrees(r.dq1d_dp) * length_step,
                       f"change of $q_{{1d}}$ per {length_step * 1000:g} mm of error [deg]", hw)
    _sensitivity_panel(axes[1], rows, others, lambda r: math.degrees(r.dq1d_dp) * rel * r.value,
                       f"change of $q_{{1d}}$ per {rel * 100:g} % of the value [deg]", hw)
    axes[1].legend(fontsize=7)
    note = f"; no first-order effect: {', '.join(skipped)} (at its limit)" if skipped else ""
    fig.suptitle("How far $q_{1d}$ moves per error in each parameter, against the $q_1$ "
                 "window for $U_\\alpha$ ± 1° (grey)")
    footer(fig, f"{sens.method(model)} of the implicit eq 13, $\\alpha_d$ = "
                f"{math.degrees(alpha_d):g}°, model {model}; narrowest window "
                f"±{hw:.2f}°{note}. {_caption(p)}")
    return fig


def _sensitivity_panel(ax, rows: dict, keys: list[str], value, ylabel: str, hw: float) -> None:
    """Bars of ``value(row)`` for each key, one colour per D; the window band ``+-hw``."""
    width = 0.8 / max(len(rows), 1)
    for i, (D, s) in enumerate(rows.items()):
        by = {r.key: r for r in s.rows}
        x = np.arange(len(keys)) + (i - (len(rows) - 1) / 2) * width
        ax.bar(x, [value(by[k]) for k in keys], width, color=colour(i),
               label=f"$D$ = {D * 100:g} cm ($q_{{1d}}$ {math.degrees(s.q1d):.1f}°)")
    ax.axhspan(-hw, hw, color="0.85", zorder=0)
    ax.set_xticks(range(len(keys)), keys, rotation=35, ha="right", fontsize=7)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.axhline(0, color="k", lw=0.6)
    ax.grid(True, axis="y", lw=0.3)


def _wrap(text: str, width: int) -> str:
    """``text`` broken into lines of at most ``width`` characters (titles that fit)."""
    import textwrap

    return "\n".join(textwrap.fill(part, width) for part in text.split("\n"))


#: A figure's line style and marker for an engine the caller gives none for.
ENGINE_STYLE = (":", "^")


@styled
def fig_referee(docs: Sequence[tuple[str, dict]], layout: dict, model: str = "coulomb",
                styles: Mapping[str, tuple[str, str]] | None = None):
    """``catchplan referee --format json`` documents of one target side by side, one panel
    each (titled by its label): every case's error of ``model`` at the contact that
    happened (measured - predicted) against ``layout["x"]``, a line per value of
    ``layout["group"]`` if any, each engine in its line style and marker of ``styles`` (name
    -> (line, marker), the engine registry's :func:`catchplan.validation.engines.styles`;
    :data:`ENGINE_STYLE` for an engine it does not name). One y
    scale for all panels, so that the engines' spread in one experiment can be read
    against another's. ``layout`` is the target's (:meth:`RefereeSpec.layout
    <catchplan.validation.targets.base.RefereeSpec.layout>`): x, x_label, y_label, group,
    group_label, band (the shaded +-tolerance), what and quantity (for the title)."""
    from matplotlib import colormaps

    if not docs:
        raise CatchplanError("no referee documents")
    fig = _figure(min(4.2 * len(docs), 17.0), 3.9)
    axes = np.atleast_1d(fig.subplots(1, len(docs), sharey=True))
    styles = dict(styles or {})
    x, group = layout["x"], layout["group"]
    every = [r["error"].get(model) for _, d in docs for r in d["records"]]
    if not any(v is not None for v in every):
        raise CatchplanError(f"no case has a {model} prediction")
    groups = sorted({r[group] for _, d in docs for r in d["records"]}) if group else [None]
    cmap = colormaps["viridis"]
    for ax, (label, doc) in zip(axes, docs):
        for engine in doc["engines"]:
            line, mark = styles.get(engine, ENGINE_STYLE)
            for gi, g in enumerate(groups):
                rows = [r for r in doc["records"] if r["engine"] == engine
                        and (g is None or r[group] == g) and r["error"].get(model) is not None]
                if not rows:
                    continue
                color = cmap(gi / max(len(groups) - 1, 1)) if group else "k"
                name = f"{engine}, {layout['group_label'].format(g)}" if group else engine
                _referee_errors(ax, rows, x, model, (line, mark), color, name)
        ax.axhline(0.0, color="0.6", lw=0.8)
        if layout["band"]:  # lines, not a fill: where the errors are small it fills the axis
            for y in (-layout["band"], layout["band"]):
                ax.axhline(y, color=GREY, lw=0.8, ls="--", zorder=0)
        ax.set_title(textwrap.fill(label, 48), fontsize=8)
        ax.set_xlabel(layout["x_label"])
    axes[0].set_ylabel(f"measured - {model} {layout['y_label']}")
    _shared_legend(fig, axes)
    target = str(docs[0][1].get("target", "")).capitalize()
    engines = list(dict.fromkeys(e for _, d in docs for e in d["engines"]))
    listed = " and ".join(engines) if len(engines) < 3 else \
        f"{', '.join(engines[:-1])} and {engines[-1]}"
    title = (f"{target}: {layout['what']} alone in {listed}, "
             f"{layout['quantity']} against {model}")
    fig.suptitle(textwrap.fill(title, int(fig.get_figwidth() * 13)), fontsize=9)
    return fig


def _shared_legend(fig, axes) -> None:
    """One legend beside the panels: every panel's lines, each label once."""
    legend: dict[str, Any] = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(lab, h)
    fig.legend(list(legend.values()), list(legend), fontsize=6.5,
               loc="outside right upper", frameon=False)


def _referee_errors(ax, rows: Sequence[dict], x: str, model: str, style: tuple[str, str],
                    color, name: str) -> None:
    """One engine's (one group's) errors of ``model`` against ``x``: a line with marks, or
    where a case ran at several touch phases, an open mark per phase and the line through
    their mean. ``style``: (line style, marker)."""
    line, mark = style
    at: dict[float, list[float]] = {}  # a case's errors, one per phase
    for r in rows:
        at.setdefault(r[x], []).append(r["error"][model])
    if all(len(v) == 1 for v in at.values()):
        ax.plot(list(at), [v[0] for v in at.values()], line, marker=mark, ms=4, lw=1.1,
                color=color, label=name)
        return
    ax.plot(list(at), [sum(v) / len(v) for v in at.values()], line, lw=1.1, color=color,
            label=f"{name} (mean over the phases)")
    ax.plot([k for k, v in at.items() for _ in v], [y for v in at.values() for y in v], mark,
            ms=3.5, mfc="none", color=color)


def referee_label(doc: dict) -> str:
    """What a referee document changed: its parameters that differ from its preset's (as
    the simulator reads them, :func:`catchplan.finger.as_simulated`), its
    physics steps per tick where it set them (``preset`` where it changed nothing), and
    its touch phases where it ran several (``referee --phases``)."""
    from .. import params as params_mod

    from ..finger import as_simulated

    try:
        base = as_simulated(params_mod.load(doc.get("preset") or "namiki2004").to_json())
    except CatchplanError:
        return "?"
    got = as_simulated(doc.get("params", {}))  # the simulator's values: what the run had
    diff = [f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}"
            for k, v in got.items() if k in base and v != base[k]]
    if doc.get("substeps"):
        diff.append(f"{doc['substeps']} substeps")
    label = ", ".join(diff) or "preset, each engine's own step"
    return f"{label}, {doc['phases']} touch phases" if doc.get("phases") else label


@styled
def fig_tip_state(records: Sequence[dict], model: str = ball.DEFAULT_BALL_MODEL, title: str = ""):
    """A ball model's error at the knocks that happened (measured U_alpha - model [deg])
    against the tip joint's state at the touching sub-step (``finger_at_contact``): its
    offset from 90 deg and its speed, one marker per knock, at the design's finger
    (``alpha_at_contact_deg``: the tip at 90 deg at rest; open) and at the finger as it was
    (``alpha_at_finger_deg``; filled), +-1 deg shaded. Records without both are left out."""
    rows = [r for r in records if r.get("alpha_meas_deg") is not None
            and r.get("finger_at_contact") and model in (r.get("alpha_at_finger_deg") or {})
            and model in (r.get("alpha_at_contact_deg") or {})]
    if not rows:
        raise CatchplanError(f"no knock in the records has model {model!r} at the finger "
                             f"(finger_at_contact, alpha_at_finger_deg)")
    meas = np.array([r["alpha_meas_deg"] for r in rows])
    design = meas - np.array([r["alpha_at_contact_deg"][model] for r in rows])
    finger = meas - np.array([r["alpha_at_finger_deg"][model] for r in rows])
    off = np.array([r["finger_at_contact"]["q2_deg"] - 90.0 for r in rows])
    rate = np.array([r["finger_at_contact"]["q2_rate_rad_s"] for r in rows])
    fig = _figure(9.0, 4.0)
    axes = fig.subplots(1, 2, sharey=True)
    within = [int(np.sum(np.abs(x) <= 1.0)) for x in (design, finger)]
    for ax, x, label in ((axes[0], off, "tip joint's $q_2$ − 90° [deg]"),
                         (axes[1], rate, r"tip joint's speed $\dot q_2$ [rad/s]")):
        ax.axhspan(-1.0, 1.0, color="0.9", zorder=0)
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.scatter(x, design, s=18, facecolors="none", edgecolors=colour(1),
                   label=f"at the design's finger (90°, at rest): {within[0]}/{len(rows)} within 1°")
        ax.scatter(x, finger, s=10, color=colour(0),
                   label=f"at the finger as it was: {within[1]}/{len(rows)} within 1°")
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"$U_\\alpha$ measured − {model} [deg]")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=7)
    fig.suptitle(title or f"{model} at the knocks that happened, {len(rows)} knocks")
    return fig
