"""The simulator harness: the only room of catchplan that imports pybullet or mujoco.

* :mod:`.engines` -- the registry of engines and :mod:`.engines.world`, the interface every
  engine implements (joint servos, contacts, effective mass, a target's body);
  :mod:`.engines.bullet_world` (pybullet) and :mod:`.engines.mujoco_world` (MuJoCo) are they;
* :mod:`.targets` -- the registry of targets, :mod:`.targets.base` what the simulator needs
  of one, and each target's trial, record, rules and controller (:mod:`.targets.ball`,
  :mod:`.targets.cylinder`, their ``_control`` modules, :mod:`.targets.cylinder_vision`);
* :mod:`.hand` -- the 8-joint hand generated as URDF and MJCF from ``finger.*`` and ``hand.*``;
* :mod:`.vision` -- two 1 kHz cameras: segment, moments, stereo (each engine renders);
* :mod:`.estimator` -- the free-fall fit of the target's centre;
* :mod:`.episode` -- the one episode loop every target shares, and the vision feed;
* :mod:`.judge` -- the judgement: named rules over the judging window;
* :mod:`.run`, :mod:`.sweep` -- trials and rates; seeded sweeps into resumable logs;
* :mod:`.strategy`, :mod:`.design` -- strategy files; screen, choose, confirm;
* :mod:`.referee` -- an action alone in each engine;
* :mod:`.filmstrip` -- a strip of film-camera frames.

pybullet and mujoco are imported only when a world is built
(``engines.bullet_world.import_pybullet``, ``engines.mujoco_world.import_mujoco``), after the
command line has checked its arguments. MuJoCo's offscreen renderer is EGL unless
``MUJOCO_GL`` says otherwise (a machine without a display has no GLFW window).
"""

import os as _os

_os.environ.setdefault("MUJOCO_GL", "egl")

# every engine's own settings (``mujoco.*``) are parameters wherever the simulator is: a
# record read here holds them (the registry imports no engine's package)
from . import engines as _engines  # noqa: E402,F401
