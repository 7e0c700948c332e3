"""Simulator speed of the cylinder catch, against the ball's, measured in the same run.

* Real-time factor (simulated seconds per wall second) of one seeded cylinder episode at
  theta = 50 deg with rendered vision, against one ball episode at D = 6 cm: their ratio is
  what the cylinder costs beyond the ball (the model-silhouette location of its centre
  every frame, and the analytic strike plan, about 1 s, made once per trial and cached).
* The cylinder's vision per stereo frame -- threshold, moments, axis from both views and
  the centre located with the model silhouette (two ray-cast iterations) -- against the
  plain measurement of the same images (threshold, moments, triangulation) in the same run.
"""

import math
import statistics
import time

from bench_episode import per_call  # run from the repository root: benchmarks/ is on the path

from catchplan.params import load
from catchplan.validation import vision
from catchplan.validation.cylinder import CylinderTrial, level_quaternion, run_cylinder
from catchplan.validation.ball import BallTrial, run_ball
from catchplan.validation.world import World


def rtf(run, n=3):
    rates = []
    for s in range(n):
        t0 = time.perf_counter()
        sim = run(s)
        rates.append(sim / (time.perf_counter() - t0))
    return statistics.median(rates)


def main():
    p = load()

    def cylinder(s):
        rec = run_cylinder(p, CylinderTrial(math.radians(50.0), seed=s))
        return rec.t_strike + 0.5 if math.isfinite(rec.t_strike) else 1.5

    def ball(s):
        rec = run_ball(p, BallTrial(D=0.06, seed=s))
        return rec.t_knock + 0.5 if math.isfinite(rec.t_knock) else 1.0

    r_cyl, r_ball = rtf(cylinder), rtf(ball)
    print(f"cylinder episode (theta 50 deg, rendered): real-time factor {r_cyl:.2f}")
    print(f"ball episode (D 6 cm, rendered):            real-time factor {r_ball:.2f}")
    print(f"the cylinder costs {r_ball / r_cyl:.2f}x the ball's wall time per simulated second")

    c = p.cylinder
    cams = vision.default_cameras()
    with World(p) as w:
        w.add_cylinder((0.0245, -0.0325, 0.2), level_quaternion(w, math.radians(50.0)))
        imgs = [vision.render(w.client, cam) for cam in cams]
    t_plain = per_call(lambda: vision.measure(cams, imgs, 0.0), 500)
    t_cyl = per_call(lambda: vision.measure(cams, imgs, 0.0, cylinder=(c.radius, c.length)), 200)
    print(f"cylinder vision per stereo frame: {t_cyl * 1e3:.2f} ms, "
          f"{t_cyl / t_plain:.1f}x the plain measurement ({t_plain * 1e3:.3f} ms)")


if __name__ == "__main__":
    main()
