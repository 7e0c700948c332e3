r"""The virtual contact model and its update law (paper sec. II-C, eq 1-5), in numbers.

Geometry in the finger frame: root joint at the origin, q1 from +Y (clockwise positive),
q2 relative to link 1, as eq 11. Callers shift world positions into this frame.

Update law, eq 5: :math:`q_d = q + J^{-1}(\Delta d - G \Delta r_o)`. Near a singular J the
inverse is replaced by damped least squares,

.. math:: J^{\#} = J^T (J J^T + \lambda^2 I)^{-1}, \qquad
          \lambda^2 = \lambda_{max}^2 \left(1 - (\sigma_{min} / \epsilon)^2\right)
          \text{ if } \sigma_{min} < \epsilon \text{ else } 0,

with :math:`\sigma_{min}` the smallest singular value of J, :data:`EPSILON` = 5 mm/rad and
:data:`LAMBDA_MAX` = 5 mm/rad: exactly eq 5 away from singularities, bounded steps near them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._generated import virtual_contact as _g

#: Smallest singular value of J [m/rad] below which damping starts.
EPSILON = 0.005
#: Damping at a singular J [m/rad].
LAMBDA_MAX = 0.005


@dataclass(frozen=True)
class VirtualContact:
    """eq 1-4 for both links: feet s [m], distances d [m], J [m/rad] and G [1].

    Shapes: ``s`` and ``d`` (..., 2); ``J`` and ``G`` (..., 2, 2).
    """

    s: np.ndarray
    d: np.ndarray
    J: np.ndarray
    G: np.ndarray


def _outputs(name: str, values) -> dict[str, np.ndarray]:
    """A generated function's outputs by name, broadcast to one shape."""
    return dict(zip(_g.OUTPUTS[name], np.broadcast_arrays(*values)))


def full(q, r_o, l1: float, l2: float, R: float) -> VirtualContact:
    """eq 1-4 at joint angles ``q`` (..., 2) [rad] and target position ``r_o`` (..., 2) [m]."""
    q = np.asarray(q, dtype=float)
    r_o = np.asarray(r_o, dtype=float)
    o = _outputs("vc_full", _g.vc_full(q[..., 0], q[..., 1], r_o[..., 0], r_o[..., 1], l1, l2, R))
    s = np.stack([o["s1"], o["s2"]], -1)
    d = np.stack([o["d1"], o["d2"]], -1)
    J = np.stack([np.stack([o["J11"], o["J12"]], -1), np.stack([o["J21"], o["J22"]], -1)], -2)
    G = np.stack([np.stack([o["G11"], o["G12"]], -1), np.stack([o["G21"], o["G22"]], -1)], -2)
    return VirtualContact(s, d, J, G)


def damping_squared(sigma_min):
    """lambda^2 of the module docstring for the smallest singular value(s) ``sigma_min``."""
    sig = np.abs(np.asarray(sigma_min, dtype=float))
    return np.where(sig < EPSILON, LAMBDA_MAX**2 * (1.0 - (sig / EPSILON) ** 2), 0.0)


def damped_inverse(J: np.ndarray) -> np.ndarray:
    """J# = J^T (J J^T + lambda^2 I)^-1 with the damping of the module docstring; (..., 2, 2)."""
    J = np.asarray(J, dtype=float)
    lam2 = damping_squared(np.linalg.svd(J, compute_uv=False)[..., -1])
    JJt = J @ np.swapaxes(J, -1, -2)
    A = JJt + lam2[..., None, None] * np.eye(J.shape[-1])
    return np.swapaxes(J, -1, -2) @ np.linalg.inv(A)


def _limit(q, q_d, max_step):
    if max_step is None:
        return q_d
    return q + np.clip(q_d - q, -max_step, max_step)


def update(q, r_o, d_cmd, dr_o, l1: float, l2: float, R: float,
           max_step: float | None = None) -> np.ndarray:
    """eq 5: the commanded joint angles q_d [rad] that bring d to ``d_cmd`` [m] (..., 2)
    while the target moves by ``dr_o`` [m] (..., 2) over the step.

    ``max_step`` [rad] clips each joint's change to what it can travel in one control
    period (e.g. ``finger.speed * dt``); None leaves eq 5 unclipped.
    """
    vc = full(q, r_o, l1, l2, R)
    delta = np.asarray(d_cmd, dtype=float) - vc.d
    rhs = delta - np.einsum("...ij,...j->...i", vc.G, np.asarray(dr_o, dtype=float))
    q = np.asarray(q, dtype=float)
    return _limit(q, q + np.einsum("...ij,...j->...i", damped_inverse(vc.J), rhs), max_step)


# --- root joint only, q2 = 90 deg ----------------------------------------------------------

_CANDIDATES = ("link1", "link2", "root", "joint", "tip")


@dataclass(frozen=True)
class RootContact:
    """Distance from the target to the nearest point of the finger (q2 = 90 deg), minus R.

    ``which`` names where the virtual contact point sits: on ``link1`` or ``link2`` (the
    foot inside the link), or clipped to the ``root``, the middle ``joint`` or the ``tip``.
    ``J`` = dd/dq1 [m/rad], ``G`` = dd/dr_o (..., 2).
    """

    d: np.ndarray
    J: np.ndarray
    G: np.ndarray
    which: np.ndarray


def root(q1, r_o, l1: float, l2: float, R: float) -> RootContact:
    """The scalar virtual contact distance for the root joint, q2 held at 90 deg."""
    q1 = np.asarray(q1, dtype=float)
    r_o = np.asarray(r_o, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        o = _outputs("vc_root", _g.vc_root(q1, r_o[..., 0], r_o[..., 1], l1, l2, R))
    ok = {"link1": (o["s1"] >= 0) & (o["s1"] <= l1), "link2": (o["s2"] >= 0) & (o["s2"] <= l2)}
    ds = np.stack([np.where(ok.get(c, True), o[f"d_{c}"], np.inf) for c in _CANDIDATES], -1)
    k = np.argmin(ds, axis=-1)

    def pick(prefix):
        arr = np.stack([o[f"{prefix}_{c}"] for c in _CANDIDATES], -1)
        return np.take_along_axis(arr, k[..., None], -1)[..., 0]

    return RootContact(
        d=pick("d"), J=pick("dd_dq1"),
        G=np.stack([pick("dd_drox"), pick("dd_droy")], -1),
        which=np.asarray(_CANDIDATES, dtype=object)[k],
    )


def root_update(q1, r_o, d_cmd, dr_o, l1: float, l2: float, R: float,
                max_step: float | None = None) -> np.ndarray:
    """eq 5 reduced to the root joint: q1d = q1 + J# (delta d - G dr_o), J# = J/(J^2 + lambda^2).

    ``max_step`` as in :func:`update`.
    """
    rc = root(q1, r_o, l1, l2, R)
    rhs = np.asarray(d_cmd, dtype=float) - rc.d - np.einsum("...i,...i->...", rc.G,
                                                            np.asarray(dr_o, dtype=float))
    q1 = np.asarray(q1, dtype=float)
    return _limit(q1, q1 + rc.J / (rc.J**2 + damping_squared(rc.J)) * rhs, max_step)


# --- a side finger's base joint ------------------------------------------------------------


@dataclass(frozen=True)
class BaseContact:
    """A base joint's virtual contact distance (:mod:`catchplan.derive.virtual_contact`):
    ``d`` [m] the target's offset across the catch plane from the nearest point of the
    finger's pad, ``J`` = dd/dphi [m/rad] and ``G`` = dd/dr_o (..., 2), in the finger's own
    frame. Over the pad (``|offset| <= half_width``) d, J and G are 0."""

    d: np.ndarray
    J: np.ndarray
    G: np.ndarray


def base(phi, reach, r_o, half_width: float = 0.0) -> BaseContact:
    r"""A side finger's base-joint virtual contact distance (derived, eq 1-4 across the plane).

    .. math:: d_b = r_{oy} - \rho \sin\varphi, \qquad J_b = -\rho\cos\varphi,
              \qquad G_b = (0, 1),

    less its clip to the pad: 0 where :math:`|d_b|` is within ``half_width``.

    Parameters
    ----------
    phi : array_like, shape (...)
        The base joint's angle [rad].
    reach : array_like, shape (...)
        The horizontal reach [m] of the finger's point that meets the target, from the base
        axis in the finger's plane (eq 11's x; toward the hand centre positive).
    r_o : array_like, shape (..., 2)
        The target's centre [m] from the base axis in the finger's own frame: x toward the
        centre, y across the catch plane.
    half_width : float
        Half the pad's width across the plane [m] the finger is counted on (0: a round tip).

    Returns
    -------
    BaseContact
        ``d`` [m], ``J`` [m/rad], each of shape (...), and ``G`` of shape (..., 2).
    """
    r_o = np.asarray(r_o, dtype=float)
    o = _outputs("vc_base", _g.vc_base(np.asarray(phi, dtype=float), np.asarray(reach, dtype=float),
                                       r_o[..., 0], r_o[..., 1]))
    beyond = np.abs(o["d"]) > half_width
    d = np.where(beyond, o["d"] - np.sign(o["d"]) * half_width, 0.0)
    G = np.stack([o["G_x"], o["G_y"]], -1) * beyond[..., None]
    return BaseContact(d=d, J=np.where(beyond, o["J"], 0.0), G=G)


def base_update(phi, reach, r_o, dr_o, half_width: float = 0.0, d_cmd=0.0,
                max_step: float | None = None) -> np.ndarray:
    r"""eq 5 for a base joint.

    .. math:: \varphi_d = \varphi + J_b^{\#}\,(d_{cmd} - d_b - G_b \Delta r_o),
              \qquad J^{\#} = J / (J^2 + \lambda^2),

    damped as the root joint's (:func:`damping_squared`): a finger whose point stands on
    the base axis cannot move it across the plane. Over the pad J is 0 and the angle stays.

    Parameters
    ----------
    phi, reach, r_o, half_width
        As in :func:`base`.
    dr_o : array_like, shape (..., 2)
        The target's move over the step [m], in the finger's frame.
    d_cmd : array_like, shape (...)
        The wanted distance [m]; 0 puts the target over the finger.
    max_step : float, optional
        Clips the change [rad], as in :func:`update`.

    Returns
    -------
    ndarray, shape (...)
        The commanded base angle [rad].
    """
    bc = base(phi, reach, r_o, half_width)
    rhs = np.asarray(d_cmd, dtype=float) - bc.d - np.einsum("...i,...i->...", bc.G,
                                                            np.asarray(dr_o, dtype=float))
    phi = np.asarray(phi, dtype=float)
    return _limit(phi, phi + bc.J / (bc.J**2 + damping_squared(bc.J)) * rhs, max_step)
