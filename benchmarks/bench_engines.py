"""The engines' speed: a referee case per engine, and a MuJoCo and a Drake catch episode
against pybullet's, all measured in the same run.

* One referee case (`catchplan referee`: the knock, or the two strikes, alone) per engine,
  the median over cases of the default table, after one warm-up case per engine (imports,
  MuJoCo's contact calibration). Aim: <= 0.2 s per case per engine.
* A whole catch with ideal vision (`validate --vision ideal`, hold test included), as wall
  time per simulated second, MuJoCo over pybullet on the same seeds; the simulated time is
  the ticks each stepped (counted at World.step). Aim: <= 1 (no slower).
* Drake (where the extra is installed) against pybullet: a referee case per target and a
  ball catch with ideal vision, as ratios (no aim: a third formulation, for refereeing).
* The converged Bullet (`pybullet-fine`, 16x pybullet's steps) against pybullet: a ball
  referee case and a ball catch, as ratios (no aim: what an experiment in it costs).
* The palm in strips (`pybullet-tiled`) against pybullet: a cylinder catch at 0 deg (a
  plain close that lands on the palm), as a ratio (no aim).
"""

import math
import statistics
import time

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.params import load
from catchplan.validation import referee
from catchplan.validation.engines import world as world_mod
from catchplan.validation.targets.ball import BallTrial, run_ball
from catchplan.validation.targets.cylinder import CylinderTrial, run_cylinder


def case_time(p, target, values, controls, engine):
    referee.run_case(p, target, values[0], engine, "coulomb", controls[0])  # warm-up
    times = []
    for v in values:
        for c in controls:
            t0 = time.perf_counter()
            referee.run_case(p, target, v, engine, "coulomb", c)
            times.append(time.perf_counter() - t0)
    return statistics.median(times)


def wall_per_sim_second(run, seeds):
    """Median wall seconds per simulated second of ``run(seed)``."""
    step = world_mod.World.step
    out = []
    for s in seeds:
        ticks = [0]

        def counted(self, *a, **k):
            ticks[0] += 1
            return step(self, *a, **k)

        world_mod.World.step = counted
        try:
            t0 = time.perf_counter()
            run(s)
            wall = time.perf_counter() - t0
        finally:
            world_mod.World.step = step
        out.append(wall / (ticks[0] * world_mod.TICK))
    return statistics.median(out)


def main():
    p = load()
    print("referee case [s] (median; aim <= 0.2 per engine)")
    for target, values, controls in (
            ("ball", [0.02, 0.04, 0.06, 0.08], [{"alpha": a} for a in (-20.0, 0.0, 20.0)]),
            ("cylinder", [math.radians(t) for t in (20, 30, 40, 50)], [{}])):
        for engine in ("pybullet", "mujoco"):
            print(f"  {target:8s} {engine:8s} {case_time(p, target, values, controls, engine):.3f}")
    print("catch episode, ideal vision: wall s per simulated s, mujoco / pybullet (aim <= 1)")
    seeds = range(3)
    for name, make in (
            ("ball D = 6 cm", lambda s, e: run_ball(p, BallTrial(D=0.06, seed=s, vision="ideal",
                                                                engine=e))),
            ("cylinder 40 deg", lambda s, e: run_cylinder(p, CylinderTrial(
                theta=math.radians(40), seed=s, vision="ideal", engine=e)))):
        make(0, "mujoco")  # warm-up: the calibration
        wb = wall_per_sim_second(lambda s: make(s, "pybullet"), seeds)
        wm = wall_per_sim_second(lambda s: make(s, "mujoco"), seeds)
        print(f"  {name:16s} pybullet {wb:.3f}  mujoco {wm:.3f}  ratio {wm / wb:.2f}")
    drake(p, seeds)
    print("pybullet-fine against pybullet (what the converged knock costs)")
    values, controls = [0.02, 0.04, 0.06, 0.08], [{"alpha": a} for a in (-20.0, 0.0, 20.0)]
    cb = case_time(p, "ball", values, controls, "pybullet")
    cf = case_time(p, "ball", values, controls, "pybullet-fine")
    print(f"  ball referee case  pybullet {cb:.3f} s  pybullet-fine {cf:.3f} s  ratio {cf / cb:.1f}")
    wb = wall_per_sim_second(lambda s: run_ball(p, BallTrial(D=0.06, seed=s, vision="ideal")), seeds)
    wf = wall_per_sim_second(lambda s: run_ball(p, BallTrial(D=0.06, seed=s, vision="ideal",
                                                             engine="pybullet-fine")), seeds)
    print(f"  ball D = 6 cm, ideal  pybullet {wb:.3f}  pybullet-fine {wf:.3f}  ratio {wf / wb:.1f}")
    print("pybullet-tiled against pybullet (what the palm in strips costs)")

    def level(s, e):
        return run_cylinder(p, CylinderTrial(theta=0.0, seed=s, vision="ideal", engine=e))

    wb = wall_per_sim_second(lambda s: level(s, "pybullet"), seeds)
    wt = wall_per_sim_second(lambda s: level(s, "pybullet-tiled"), seeds)
    print(f"  cylinder 0 deg, ideal  pybullet {wb:.3f}  pybullet-tiled {wt:.3f}  "
          f"ratio {wt / wb:.1f}")


def drake(p, seeds) -> None:
    """Drake against pybullet: a referee case per target, a ball catch (ideal vision)."""
    try:
        import pydrake  # noqa: F401
    except ImportError:
        print("drake against pybullet: skipped (pip install 'catchplan[drake]')")
        return
    print("drake against pybullet (its 32 steps a tick at 1 ms contacts)")
    for target, values, controls in (
            ("ball", [0.04, 0.06], [{"alpha": a} for a in (-10.0, 0.0)]),
            ("cylinder", [math.radians(t) for t in (30, 40)], [{}])):
        cb = case_time(p, target, values, controls, "pybullet")
        cd = case_time(p, target, values, controls, "drake")
        print(f"  {target:8s} referee case  pybullet {cb:.3f} s  drake {cd:.3f} s  "
              f"ratio {cd / cb:.1f}")
    wb = wall_per_sim_second(lambda s: run_ball(p, BallTrial(D=0.06, seed=s, vision="ideal")), seeds)
    wd = wall_per_sim_second(lambda s: run_ball(p, BallTrial(D=0.06, seed=s, vision="ideal",
                                                             engine="drake")), seeds)
    print(f"  ball D = 6 cm, ideal  pybullet {wb:.3f}  drake {wd:.3f}  ratio {wd / wb:.1f}")


if __name__ == "__main__":
    main()
