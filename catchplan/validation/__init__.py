"""The PyBullet validation harness (installed as ``catchplan.validation``).

The only room of catchplan that imports pybullet. Placeholder until the harness issue
lands: the hand, the two 1 kHz cameras, the estimator, the controller and the episodes.
"""
