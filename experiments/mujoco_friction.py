"""MuJoCo's friction in a sliding impact, lever by lever.

For each setting of the model options a contact depends on (the friction cone, impratio,
the pair's ``solreffriction``, ``noslip_iterations``, ``solimp``'s impedance, the contact
time), each target's pair with the hand is calibrated as the engine calibrates it
(drop-test e, slide-test mu: :func:`pair_contact`) and then hit in a sliding impact
(:func:`oblique_test`) at 1.5 and 3 times the least slip that keeps a Coulomb impact
sliding. Coulomb's answer is the pair's mu for the tangential / normal impulse and its e
for the rebound; the table says how far each lever's is from it.

    .venv/bin/python experiments/mujoco_friction.py > figures/mujoco-friction.json
"""

from __future__ import annotations

import argparse
import json
import sys

from catchplan import params, pin_numerics

pin_numerics()

from catchplan.validation.engines import mujoco_world as MW  # noqa: E402

#: (name, Solver changes, contact time [ms]) for each lever tried, from friction on the
#: contact's own reference (``mujoco.friction_ratio`` 0).
LEVERS = [
    ("baseline: elliptic, impratio 10", {}, 1.0),
    ("impratio 1", {"impratio": 1.0}, 1.0),
    ("impratio 100", {"impratio": 100.0}, 1.0),
    ("pyramidal cone", {"elliptic": False}, 1.0),
    ("noslip_iterations 10", {"noslip_iterations": 10}, 1.0),
    ("noslip_iterations 50", {"noslip_iterations": 50}, 1.0),
    ("solreffriction 2 steps (fast_friction)", {"fast_friction": True}, 1.0),
    ("solreffriction 0.2 ms", {"friction_time": 2e-4}, 1.0),
    ("friction_ratio 0.5", {"friction_ratio": 0.5}, 1.0),
    ("friction_ratio 1 (the default)", {"friction_ratio": 1.0}, 1.0),
    ("friction_ratio 1.5", {"friction_ratio": 1.5}, 1.0),
    ("friction_ratio 1, solimp 0.9", {"friction_ratio": 1.0, "impedance": 0.9}, 1.0),
    ("friction_ratio 1, solimp 0.999", {"friction_ratio": 1.0, "impedance": 0.999}, 1.0),
    ("contact 0.25 ms", {}, 0.25),
    ("contact 0.25 ms, solreffriction 0.2 ms", {"friction_time": 2e-4}, 0.25),
    ("contact 0.25 ms, friction_ratio 1 (the default)", {"friction_ratio": 1.0}, 0.25),
]


def measure(p, changes: dict, contact_ms: float) -> list[dict]:
    """Each target's pair under one lever: calibrated, then hit sliding."""
    from dataclasses import replace

    steps = max(1, round(MW.STEPS_PER_CONTACT / contact_ms))
    solver = replace(MW.Solver.of(p, 1e-3 / steps), **{"friction_ratio": 0.0, **changes})
    rows = []
    for name, e, mu in (("ball", p.contact.e, p.contact.mu),
                        ("cylinder", p.cylinder.e, p.cylinder.mu)):
        pc = MW.pair_contact(e, mu, solver, contact_ms * 1e-3)
        row = {"pair": name, "e": e, "mu": mu, "friction_written": pc.friction,
               "drop_e": pc.e_measured, "slide_mu": pc.mu_measured}
        for slip in (1.5, 3.0):
            m, r = MW.oblique_test(pc, solver, slip=slip)
            row[f"impact_mu_slip{slip:g}"] = m
            row[f"impact_e_slip{slip:g}"] = r
        rows.append(row)
    return rows


def main(argv=None) -> int:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args(argv)
    p = params.load()
    out = []
    for lever, changes, ms in LEVERS:
        for row in measure(p, changes, ms):
            out.append({"lever": lever, "contact_ms": ms, **row})
            print(f"{lever:42s} {row['pair']:8s} slide_mu {row['slide_mu']:.3f} "
                  f"impact_mu {row['impact_mu_slip1.5']:.3f}/{row['impact_mu_slip3']:.3f} "
                  f"drop_e {row['drop_e']:.3f} impact_e {row['impact_e_slip1.5']:.3f}/"
                  f"{row['impact_e_slip3']:.3f}", file=sys.stderr)
    json.dump({"rows": out}, sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
