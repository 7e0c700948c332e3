"""Simulator speed of the cylinder catch, against the ball's, measured in the same run.

* Real-time factor (simulated seconds per wall second) of one seeded cylinder episode at
  theta = 50 deg with rendered vision, against one ball episode at D = 6 cm: their ratio is
  what the cylinder costs beyond the ball (the model-silhouette location of its centre
  every frame, the strike angles for the measured centre every control tick, and the
  analytic strike plan, made once per trial and cached). Aim: <= 1.5x.
* The cylinder's vision per stereo frame -- threshold, moments, axis from both views and
  the centre located with the model silhouette (two iterations of its outline's centroid)
  -- as an episode runs it (search windows around the last frame's blobs) against the
  plain measurement of the same images (threshold, moments, triangulation) in the same
  run. Aim: <= 0.5 ms.
"""

import math

from bench_episode import per_call, rtf, search_windows  # run from the repository root

from catchplan.params import load
from catchplan.validation import vision
from catchplan.validation.cylinder import CylinderTrial, level_quaternion, run_cylinder
from catchplan.validation.ball import BallTrial, run_ball
from catchplan.validation.bullet_world import BulletWorld as World


def main():
    p = load()

    r_cyl = rtf(lambda s: run_cylinder(p, CylinderTrial(math.radians(50.0), seed=s)))
    r_ball = rtf(lambda s: run_ball(p, BallTrial(D=0.06, seed=s)))
    print(f"cylinder episode (theta 50 deg, rendered): real-time factor {r_cyl:.2f}")
    print(f"ball episode (D 6 cm, rendered):            real-time factor {r_ball:.2f}")
    print(f"the cylinder costs {r_ball / r_cyl:.2f}x the ball's wall time per simulated second")

    c = p.cylinder
    cams = vision.default_cameras()
    with World(p) as w:
        w.add_cylinder((0.0245, -0.0325, 0.2), level_quaternion(w, math.radians(50.0)))
        imgs = [vision.render(w.client, cam) for cam in cams]
    cyl = (c.radius, c.length)
    windows = search_windows(cams, imgs, cylinder=cyl)
    t_plain = per_call(lambda: vision.measure(cams, imgs, 0.0, windows=windows), 2000)
    t_cyl = per_call(lambda: vision.measure(cams, imgs, 0.0, cylinder=cyl, windows=windows), 1000)
    print(f"cylinder vision per stereo frame: {t_cyl * 1e3:.2f} ms (aim <= 0.5), "
          f"{t_cyl / t_plain:.1f}x the plain measurement ({t_plain * 1e3:.3f} ms)")


if __name__ == "__main__":
    main()
