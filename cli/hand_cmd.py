"""``catchplan hand``: the simulator's hand, generated from the parameters."""

from __future__ import annotations

import math

import click

from .common import (dumps_json, envelope, format_option, format_rows, load_params, note, out,
                     param_options, refuse_clashes)


#: What each finger does in the ball's catch.
BALL_ROLE = {"R": "knocks", "L": "catches", "M": "catches"}


def _cylinder_role(finger: str) -> str:
    """The finger's name in the cylinder's catch (paper Fig. 8) for theta >= 0 and < 0."""
    from catchplan.cylinder.strike import roles

    def name(r) -> str:
        return next(f"F{i}" for i, f in enumerate((r.f1, r.f2, r.f3), 1) if f == finger)

    a, b = name(roles(1.0)), name(roles(-1.0))
    return a if a == b else f"{a}/{b}"


@click.command("hand", short_help="Describe the simulated 8-joint hand; write it as URDF or MJCF.")
@click.option("--urdf", "urdf_path", type=click.Path(dir_okay=False), default=None,
              metavar="FILE", help="Write the generated hand to FILE (URDF, for pybullet).")
@click.option("--mjcf", "mjcf_path", type=click.Path(dir_okay=False), default=None,
              metavar="FILE", help="Write the same hand to FILE (MJCF, for MuJoCo).")
@format_option
@param_options
def command(urdf_path, mjcf_path, fmt, preset, config, sets):
    """The three-fingered, eight-joint hand the simulator uses, built from finger.l1,
    finger.l2, finger.base, finger.speed and the hand.* parameters (link radius and masses,
    palm, middle-finger offset, joint ranges, torque limit, rotor inertia, servo): its
    joints and ranges, the actuator model and the full-torque close time.

    \b
    Examples:
      catchplan hand
      catchplan hand --urdf hand.urdf --set finger.l1=0.07 --set hand.torque_limit=4
      catchplan hand --mjcf hand.xml
    """
    from pathlib import Path

    from catchplan.io import write_text
    from catchplan.validation import hand as H

    refuse_clashes({"--urdf": urdf_path, "--mjcf": mjcf_path}, {"--config": config})
    p = load_params(preset, config, sets)
    spec = H.spec_from(p)
    for flag, target, text in (("--urdf", urdf_path, H.urdf), ("--mjcf", mjcf_path, H.mjcf)):
        if target is None:
            continue
        path = Path(target)
        if not path.parent.exists():
            raise click.UsageError(f"{flag} {target!r}: folder {str(path.parent)!r} does not exist")
        write_text(path, text(spec))
        note(f"wrote {path}")
    ranges = {"base": spec.base_range, "root": spec.root_range, "tip": spec.tip_range}
    rows = []
    for name in H.JOINTS:
        finger, kind = name.split("_")
        lo, hi = ranges[kind]
        rows.append({"joint": name, "finger": finger, "ball": BALL_ROLE[finger],
                     "cylinder": _cylinder_role(finger), "kind": kind,
                     "min_deg": math.degrees(lo), "max_deg": math.degrees(hi),
                     "torque_N_m": spec.hand.torque_limit, "rotor_inertia_kg_m2": spec.hand.rotor_inertia})
    facts = {"mass_kg": spec.mass, "link_radius_m": spec.hand.link_radius,
             "full_torque_close_180_s": H.full_torque_close_time(spec),
             "max_speed_rad_s": spec.max_speed}
    if fmt == "json":
        out(dumps_json(envelope("hand", p, hand=facts, rows=rows)) + "\n")
        return
    text = format_rows(rows, fmt, list(rows[0]), digits={"rotor_inertia_kg_m2": 4},
                       header="catchplan hand: fingers R, L (its mirror image) and M "
                       "(middle); their roles in the ball's catch and the cylinder's (F1, "
                       "F2, F3 of the paper's Fig. 8, for theta >= 0 / theta < 0)")
    out(text)
    if fmt == "text":
        pad = spec.hand.pad_width
        pads = f", links {pad * 1000:g} mm wide pads across their plane" if pad > 0 else ""
        out(f"# mass {spec.mass:.3f} kg, fingertip radius {spec.hand.link_radius * 1000:g} mm"
            f"{pads}, 180 deg at full torque in {facts['full_torque_close_180_s'] * 1000:.0f} ms "
            f"(rotor inertia only)\n")
