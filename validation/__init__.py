"""The simulator harness: the only room of catchplan that imports pybullet or mujoco.

* :mod:`.hand` -- the 8-joint hand generated as URDF and MJCF from ``finger.*`` and ``hand.*``;
* :mod:`.world` -- the interface every engine implements: joint servos, contacts, effective
  mass; :mod:`.engines` registers the engines, :mod:`.bullet_world` (pybullet) and
  :mod:`.mujoco_world` (MuJoCo) are they; :mod:`.referee` runs an action in each;
* :mod:`.vision` -- two 1 kHz cameras: render, segment, moments, stereo;
* :mod:`.estimator` -- the free-fall fit of the target's centre;
* :mod:`.episode` -- the one episode loop every target shares, and the vision feed;
* :mod:`.judge` -- the judgement: named rules over the judging window;
* :mod:`.ball`, :mod:`.ball_control` -- the ball: trial, record, rules; run-up and eq 5;
* :mod:`.cylinder`, :mod:`.cylinder_control` -- the cylinder: trial, record, rules; the
  strike profiles, eq 5 on the cross-section, the grasp;
* :mod:`.simtarget`, :mod:`.targets` -- what the simulator needs of a target, and the
  registry of them;
* :mod:`.run`, :mod:`.sweep` -- trials and rates; seeded sweeps into resumable logs;
* :mod:`.filmstrip` -- a strip of film-camera frames.

pybullet and mujoco are imported only when a world is built (``bullet_world.import_pybullet``,
``mujoco_world.import_mujoco``), after the command line has checked its arguments. MuJoCo's
offscreen renderer is EGL unless ``MUJOCO_GL`` says otherwise (a machine without a
display has no GLFW window).
"""

import os as _os

_os.environ.setdefault("MUJOCO_GL", "egl")
