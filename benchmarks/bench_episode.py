"""Simulator speed: one seeded ball episode, and the vision pipeline per stereo frame.

* Real-time factor (simulated seconds per wall second) of one episode with both cameras
  rendering every tick until the knock (`--vision render`, the default), against the same
  episode reading the true pose (`--vision ideal`, physics and control only) measured in
  the same run: their ratio is what the two cameras cost. Aim: RTF >= 1.0 on one core.
* The vision pipeline per stereo frame -- colour threshold, moments and triangulation of two
  128 x 128 images (no rendering) -- as an episode runs it (each view searched first in the
  window around the last frame's blob, `vision.find_blob`) and on the whole images,
  against the real chip's 1 ms budget (aim <= 0.1 ms), and against a same-run baseline:
  one `numpy.sum` over the two images (touching the pixels once).
* The episode against the bare engine: the same hand URDF and a ball, stepped the same
  number of physics sub-steps a simulated second with nothing else (no servo, no contact
  check, no vision, no controller), in the same run: the ratio is what the trial costs
  beyond its physics. Aim: <= 1.5x with rendered vision.
* One TinyRenderer frame, for scale.
"""

import statistics
import time


import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.params import load
from catchplan.validation import vision
from catchplan.validation.targets.ball import BallTrial, run_ball
from catchplan.validation.engines.bullet_world import BulletWorld as World
from catchplan.validation.engines.world import TICK
from catchplan.validation.targets.ball import body as ball_body


def rtf(run, n=3):
    """Median simulated seconds per wall second of ``run(seed)`` over ``n`` seeds; the
    simulated time is the ticks the episode stepped (counted at World.step, the hold test
    included), so every target is timed over what it actually simulated."""
    rates = []
    step = World.step
    for s in range(n):
        ticks = [0]

        def counted(self, *a, **k):
            ticks[0] += 1
            return step(self, *a, **k)

        World.step = counted
        try:
            t0 = time.perf_counter()
            run(s)
            wall = time.perf_counter() - t0
        finally:
            World.step = step
        rates.append(ticks[0] * TICK / wall)
    return statistics.median(rates)


def episode_rtf(p, vision_mode, n=3):
    """:func:`rtf` of a D = 6 cm ball episode."""
    return rtf(lambda s: run_ball(p, BallTrial(D=0.06, seed=s, vision=vision_mode)), n)


def bare_engine_rtf(p, seconds=0.5):
    """Simulated seconds per wall second of the bare engine: the hand at rest and a ball
    falling past it, ``seconds`` of simulated time in the world's own physics steps."""
    with World(p) as w:
        w.add_body(ball_body(w.p, (-0.06, 0.0, 0.6)))
        n = int(round(seconds / TICK)) * w.substeps
        t0 = time.perf_counter()
        for _ in range(n):
            w.physics_step()
        return seconds / (time.perf_counter() - t0)


def per_call(fn, n):
    fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def search_windows(cams, imgs, **measure):
    """The windows an episode searches the next frame in, from a measurement of ``imgs``."""
    obs = vision.measure(cams, imgs, 0.0, **measure)
    return obs.windows([im.shape[:2] for im in imgs])


def main():
    p = load()
    rtf_render = episode_rtf(p, "render")
    rtf_ideal = episode_rtf(p, "ideal")
    print(f"episode, rendered vision: real-time factor {rtf_render:.2f} (aim >= 1.0)")
    print(f"episode, ideal vision:    real-time factor {rtf_ideal:.2f}")
    print(f"cost of the two cameras:  {rtf_ideal / rtf_render:.2f}x the wall time of physics + control")
    bare = statistics.median(bare_engine_rtf(p) for _ in range(3))
    print(f"bare engine, same sub-steps: real-time factor {bare:.2f}; the trial costs "
          f"{bare / rtf_render:.2f}x it rendered (aim <= 1.5), {bare / rtf_ideal:.2f}x with "
          f"ideal vision")

    cams = vision.default_cameras()
    with World(p) as w:
        w.add_body(ball_body(w.p, (-0.06, 0.0, 0.2)))
        imgs = [w.render(c) for c in cams]
        t_render = per_call(lambda: w.render(cams[0]), 200)
    windows = search_windows(cams, imgs)
    t_pipe = per_call(lambda: vision.measure(cams, imgs, 0.0, windows=windows), 2000)
    t_full = per_call(lambda: vision.measure(cams, imgs, 0.0), 2000)
    t_base = per_call(lambda: [im.sum() for im in imgs], 2000)
    print(f"vision pipeline per stereo frame: {t_pipe * 1e3:.3f} ms "
          f"({t_pipe / 1e-3:.2f} of the chip's 1 ms; aim <= 0.1 ms); "
          f"whole images {t_full * 1e3:.3f} ms")
    print(f"  against numpy.sum over both images ({t_base * 1e3:.3f} ms): {t_pipe / t_base:.1f}x")
    print(f"one 128x128 TinyRenderer frame: {t_render * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
