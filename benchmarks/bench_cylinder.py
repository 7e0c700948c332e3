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
* The floor Bullet's own step sets under that ratio: the wall time each episode spends
  inside ``stepSimulation`` (per simulated second), and the ratio the cylinder would have
  if everything else it does cost no more than the ball's -- the ball's wall time plus the
  cylinder's extra stepping, over the ball's.
"""

import math
import time

from bench_episode import per_call, search_windows  # run from the repository root

from catchplan.params import load
from catchplan.validation import vision
from catchplan.validation.targets.cylinder import CylinderTrial, level_quaternion, run_cylinder
from catchplan.validation.targets.ball import BallTrial, run_ball
from catchplan.validation.engines.bullet_world import BulletWorld as World
from catchplan.validation.engines.world import TICK
from catchplan.validation.targets.cylinder import body as cylinder_body
from catchplan.validation.targets import cylinder_vision


def episode(run):
    """Wall seconds per simulated second of ``run()``, and of that inside Bullet's
    ``stepSimulation`` (the simulated time is the ticks stepped, as bench_episode.rtf counts them)."""
    inside, ticks = [0.0], [0]
    physics_step, step = World.physics_step, World.step

    def timed(self):
        t0 = time.perf_counter()
        physics_step(self)
        inside[0] += time.perf_counter() - t0

    def counted(self, *a, **k):
        ticks[0] += 1
        return step(self, *a, **k)

    World.physics_step, World.step = timed, counted
    try:
        t0 = time.perf_counter()
        run()
        wall = time.perf_counter() - t0
    finally:
        World.physics_step, World.step = physics_step, step
    sim = ticks[0] * TICK
    return wall / sim, inside[0] / sim


def main(n=5):
    p = load()
    cyl = lambda: run_cylinder(p, CylinderTrial(math.radians(50.0), seed=0))  # noqa: E731
    ball = lambda: run_ball(p, BallTrial(D=0.06, seed=0))  # noqa: E731
    ball()  # warm: imports, the first world
    # interleaved, the fastest of n of each: a drift of the shared machine's speed hits
    # both alike, and a run slowed by a neighbour drops out
    runs = [(episode(cyl), episode(ball)) for _ in range(n)]
    c = min((r[0] for r in runs), key=lambda x: x[0])
    b = min((r[1] for r in runs), key=lambda x: x[0])
    print(f"cylinder episode (theta 50 deg, rendered): real-time factor {1 / c[0]:.2f}")
    print(f"ball episode (D 6 cm, rendered):            real-time factor {1 / b[0]:.2f}")
    print(f"the cylinder costs {c[0] / b[0]:.2f}x the ball's wall time per simulated second "
          f"(the fastest of {n} runs each, interleaved; aim <= 1.5)")
    print(f"inside Bullet's step per simulated second: cylinder {c[1]:.2f} s, ball {b[1]:.2f} s; "
          f"were all else no dearer than the ball's, the ratio would be "
          f"{(b[0] + c[1] - b[1]) / b[0]:.2f}x")

    t_cyl, t_plain = vision_per_frame(p)
    print(f"cylinder vision per stereo frame: {t_cyl * 1e3:.2f} ms (aim <= 0.5), "
          f"{t_cyl / t_plain:.1f}x the plain measurement ({t_plain * 1e3:.3f} ms)")


def vision_per_frame(p, n_plain=2000, n_cyl=1000):
    """Seconds per stereo frame of the cylinder's measurement (its silhouette's locator)
    and of the plain one, in the search windows, on one rendered pair at 50 deg."""
    c = p.cylinder
    cams = vision.default_cameras()
    with World(p) as w:
        w.add_body(cylinder_body(w.p, (0.0245, -0.0325, 0.2), level_quaternion(w, math.radians(50.0))))
        imgs = [w.render(cam) for cam in cams]
    locate = cylinder_vision.locator(c.radius, c.length)
    windows = search_windows(cams, imgs, locate=locate)
    t_plain = per_call(lambda: vision.measure(cams, imgs, 0.0, windows=windows), n_plain)
    t_cyl = per_call(lambda: vision.measure(cams, imgs, 0.0, locate=locate, windows=windows), n_cyl)
    return t_cyl, t_plain


if __name__ == "__main__":
    main()
