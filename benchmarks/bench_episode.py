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
* The floor under that ratio: the engine's own ``stepSimulation`` inside the same ideal-vision
  episodes, per physics step, against the bare engine's. The trial's steps resolve the
  ball's contacts and drive eight servoed joints, so they cost more than the bare engine's
  at rest; what lies above this floor is the servo, the contact checks and the controller.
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
from catchplan.validation.engines.world import SUBSTEPS, TICK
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


def stepping_per_step(p, n=3):
    """Mean wall seconds of one ``physics_step`` inside ``n`` ideal-vision D = 6 cm
    episodes (the engine's own work in a trial), and the trials' wall seconds per step."""
    step = World.physics_step
    spent = [0.0, 0]

    def timed(self):
        t0 = time.perf_counter()
        step(self)
        spent[0] += time.perf_counter() - t0
        spent[1] += 1

    World.physics_step = timed
    try:
        t0 = time.perf_counter()
        for s in range(n):
            run_ball(p, BallTrial(D=0.06, seed=s, vision="ideal"))
        wall = time.perf_counter() - t0
    finally:
        World.physics_step = step
    return spent[0] / spent[1], wall / spent[1]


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


def one_round(p):
    """One round, each measurement beside its baseline: the rendered and the ideal-vision
    episode, the bare engine, and the stepping inside the trial. The machine's speed drifts
    between rounds, so each ratio is taken within its round."""
    r = {"render": episode_rtf(p, "render"), "ideal": episode_rtf(p, "ideal"),
         "bare": bare_engine_rtf(p)}
    r["inside"], r["total"] = stepping_per_step(p)
    r["bare_step"] = 1.0 / (r["bare"] * round(1.0 / TICK) * SUBSTEPS)
    return r


def spread(values, fmt="{:.2f}"):
    """``lo-hi`` over the rounds."""
    return "-".join(fmt.format(v) for v in (min(values), max(values)))


def main(rounds=3):
    p = load()
    rs = [one_round(p) for _ in range(rounds)]
    print(f"over {rounds} rounds (each ratio within its round):")
    print(f"episode, rendered vision: real-time factor {spread([r['render'] for r in rs])} (aim >= 1.0)")
    print(f"episode, ideal vision:    real-time factor {spread([r['ideal'] for r in rs])}")
    print(f"cost of the two cameras:  {spread([r['ideal'] / r['render'] for r in rs])}x the wall "
          f"time of physics + control")
    print(f"the trial against the bare engine, same sub-steps: "
          f"{spread([r['bare'] / r['render'] for r in rs])}x rendered (aim <= 1.5), "
          f"{spread([r['bare'] / r['ideal'] for r in rs])}x with ideal vision")
    print(f"  the floor: a physics step inside the trial against the bare engine's "
          f"{spread([r['inside'] / r['bare_step'] for r in rs])}x "
          f"({spread([r['inside'] * 1e6 for r in rs], '{:.1f}')} us against "
          f"{spread([r['bare_step'] * 1e6 for r in rs], '{:.1f}')} us); the whole trial "
          f"(ideal vision) {spread([r['total'] / r['inside'] for r in rs])}x its own stepping")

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
