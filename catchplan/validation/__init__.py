"""The PyBullet validation harness: the only room of catchplan that imports pybullet.

* :mod:`.hand` -- the 8-joint hand generated as URDF from ``finger.*`` and ``hand.*``;
* :mod:`.world` -- engine settings, joint servos, contacts, effective mass;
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

pybullet is imported only when a world is built (``bullet_world.import_pybullet``), after the
command line has checked its arguments.
"""
