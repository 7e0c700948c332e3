r"""The target's state from recent vision samples: least squares on free fall.

Over a window of the latest stereo positions :math:`p_i` at times :math:`t_i`, each
coordinate is fitted with a line, the vertical one after removing the known fall,

.. math:: p_i + \tfrac12 g (t_i - t_0)^2 \hat z = p_0 + v_0 (t_i - t_0),

so two unknowns per axis are solved from all samples at once (:func:`numpy.linalg.lstsq`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from catchplan.params import GRAVITY


@dataclass(frozen=True)
class Estimate:
    """Position [m] and velocity [m/s] at time ``t0`` [s], from ``n`` samples with RMS
    residual ``rms`` [m]; ``xy_mean`` the mean horizontal position of every sample so far
    (the centre of a target dropped without horizontal motion: less noisy than the fit's,
    and mostly from frames high above the hand, where nothing hides the target)."""

    t0: float
    position: np.ndarray
    velocity: np.ndarray
    n: int
    rms: float
    xy_mean: np.ndarray | None = None

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Predicted position and velocity at time ``t`` (free fall)."""
        dt = t - self.t0
        g = np.array([0.0, 0.0, -GRAVITY])
        return self.position + self.velocity * dt + 0.5 * g * dt * dt, self.velocity + g * dt

    def time_at_height(self, z: float) -> float:
        """The later time at which the predicted centre height is ``z``; NaN if never."""
        z0, vz = self.position[2], self.velocity[2]
        # z0 + vz s - g s^2 / 2 = z
        a, b, c = -0.5 * GRAVITY, vz, z0 - z
        disc = b * b - 4 * a * c
        if disc < 0:
            return math.nan
        s = (-b - math.sqrt(disc)) / (2 * a)
        return self.t0 + s


class FreeFallEstimator:
    """Least-squares free-fall fit over the last ``window`` samples (at least ``min_samples``)."""

    def __init__(self, window: int = 30, min_samples: int = 6):
        self.samples: deque[tuple[float, np.ndarray]] = deque(maxlen=window)
        self.min_samples = min_samples
        self._xy_sum = np.zeros(2)
        self._count = 0
        self._last: Estimate | None = None

    def add(self, t: float, position) -> None:
        pos = np.asarray(position, dtype=float)
        self.samples.append((float(t), pos))
        self._xy_sum += pos[:2]
        self._count += 1
        self._last = None

    def estimate(self) -> Estimate | None:
        """The fit over the window (None with fewer than ``min_samples``); the same
        :class:`Estimate` again until a sample is added."""
        if len(self.samples) < self.min_samples:
            return None
        if self._last is None:
            self._last = self._fit()
        return self._last

    def _fit(self) -> Estimate:
        t = np.array([s[0] for s in self.samples])
        P = np.stack([s[1] for s in self.samples])
        t0 = t[-1]
        s = t - t0
        Y = P.copy()
        Y[:, 2] += 0.5 * GRAVITY * s * s
        A = np.stack([np.ones_like(s), s], 1)
        coef, *_ = np.linalg.lstsq(A, Y, rcond=None)
        resid = Y - A @ coef
        return Estimate(t0, coef[0], coef[1], len(t), float(np.sqrt(np.mean(resid**2))),
                        self._xy_sum / self._count)
