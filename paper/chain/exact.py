"""The chain with the paper's exact torque (Eq. Torque) in the time domain: the reference for the series.

:class:`ExactChain` is the first-order right-hand side ``x' = f(t, x)`` of
:func:`paper.chain.model.exact_equations` at numbers (the same small-angle inertia and fluid
damping; only the torque is exact), in scalar ``math`` so that the integrator's many small
calls stay cheap, and picklable so that :func:`volterra_sym.sweep` ships it to worker
processes. :func:`simulate_point` runs :func:`volterra_sym.simulate_first_order` (the
library's converged steady state: DOP853 at ``rtol = 1e-10``, the first harmonics by
projection over whole periods) once per joint, with that joint's angle first in the state
(the entry point reports the state's first component).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from volterra_sym import simulate_first_order
from volterra_sym.errors import SimulationError

from paper import joint
from paper.chain import model

__all__ = ["numeric_matrices", "decay_rate", "INERTIA", "ExactChain", "ChainResponse", "simulate_point", "HARMONICS"]

#: Harmonics ``c(0..HARMONICS)`` kept per joint.
HARMONICS = 3


def numeric_matrices(n: int, params: joint.JointParameters = joint.TABLE) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(M^-1, zeta M^-1 C, M^-1 b)`` of the chain per unit inertia, as float arrays."""
    Minv = np.linalg.inv(np.array(model.mass_matrix(n).tolist(), dtype=float))
    C = np.array(model.damping_matrix(n).tolist(), dtype=float)
    b = np.array(model.forcing_vector(n).tolist(), dtype=float)[:, 0]
    return Minv, params.zeta * Minv @ C, Minv @ b


def decay_rate(F: Sequence[float], params: joint.JointParameters = joint.TABLE) -> float:
    """Slowest decay rate (1/s) of the linearised chain at tensions ``F``: ``min(-Re(eigenvalues))``."""
    n = len(F)
    Minv, D, _ = numeric_matrices(n, params)
    k = np.diag(joint.duffing_coefficients(np.asarray(F, dtype=float), params)[0])
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ k, -D]])
    return float(np.min(-np.linalg.eigvals(A).real))


#: The inertia models of :class:`ExactChain`.
INERTIA = ("small-angle", "full")


@dataclass(frozen=True)
class ExactChain:
    """``x' = f(t, x)`` of the exact-torque chain at tensions ``F`` and forcing ``Q0 sin(Omega t)``.

    The state is ``(theta_j, theta_j', ...)`` for the joints in the order ``joints`` (a
    permutation of ``0..n-1``): the first joint listed is the simulation's output.

    ``inertia="small-angle"`` is the model of :func:`paper.chain.model.exact_equations` (the mass
    matrix of the straight chain). ``inertia="full"`` keeps the rods' whole kinetic energy:
    with ``A`` the straight-chain mass matrix in the absolute angles ``phi``
    (:func:`paper.chain.model.absolute_mass_matrix`), ``M_ik(phi) = A_ik cos(phi_i - phi_k)`` and
    the centripetal torques ``h_i = sum_k A_ik sin(phi_i - phi_k) phi_k'**2`` (Lagrange's
    equations of ``T = 1/2 phi'^T M(phi) phi'``), so the joints obey
    ``T^T (M(phi) T theta'' + h) + zeta C theta' + tau/I = b Gamma``: the terms the Taylor model
    neglects, to measure what neglecting them costs.
    """

    F: tuple[float, ...]
    Omega: float
    Q0: float
    joints: tuple[int, ...]
    params: joint.JointParameters = joint.TABLE
    inertia: str = "small-angle"

    def __post_init__(self) -> None:
        n = len(self.F)
        if sorted(self.joints) != list(range(n)):
            raise SimulationError(f"`joints` must be a permutation of 0..{n - 1}; got {self.joints!r}")
        if self.inertia not in INERTIA:
            raise SimulationError(f"`inertia` must be one of {INERTIA}; got {self.inertia!r}")
        Minv, D, b = numeric_matrices(n, self.params)
        object.__setattr__(self, "_rows", tuple((tuple(Minv[i]), tuple(D[i]), float(b[i])) for i in range(n)))
        A = np.array(model.absolute_mass_matrix(n).tolist(), dtype=float)
        Tm = np.array(model.angle_map(n).tolist(), dtype=float)
        C = self.params.zeta * np.array(model.damping_matrix(n).tolist(), dtype=float)
        b_raw = np.array(model.forcing_vector(n).tolist(), dtype=float)[:, 0]
        object.__setattr__(self, "_full", (A, Tm, C, b_raw))

    def _torques(self, theta: list[float]) -> list[float]:
        p = self.params
        out = []
        for th, f in zip(theta, self.F):
            length = math.sqrt(p.eps**2 + 4 * p.rd * math.sin(th / 2) ** 2)
            out.append((p.K * (length - p.eps) + f) / length * p.rd * math.sin(th) / p.I)
        return out

    def _full_accelerations(self, theta, rate, tau, gamma) -> np.ndarray:
        A, Tm, C, b = self._full
        phi, phidot = np.cumsum(theta), np.cumsum(rate)
        diff = phi[:, None] - phi[None, :]
        h = (A * np.sin(diff)) @ phidot**2
        M = Tm.T @ (A * np.cos(diff)) @ Tm
        return np.linalg.solve(M, b * gamma - C @ np.asarray(rate) - np.asarray(tau) - Tm.T @ h)

    def __call__(self, t: float, x: Sequence[float]) -> list[float]:
        n = len(self.F)
        theta, rate = [0.0] * n, [0.0] * n
        for slot, j in enumerate(self.joints):
            theta[j], rate[j] = x[2 * slot], x[2 * slot + 1]
        tau = self._torques(theta)
        gamma = self.Q0 * math.sin(self.Omega * t)
        if self.inertia == "full":
            acc = self._full_accelerations(theta, rate, tau, gamma)
            return [v for j in self.joints for v in (rate[j], float(acc[j]))]
        out = []
        for j in self.joints:
            minv, d, b = self._rows[j]
            acc = b * gamma - sum(mi * ti for mi, ti in zip(minv, tau)) - sum(di * ri for di, ri in zip(d, rate))
            out.extend((rate[j], acc))
        return out


@dataclass(frozen=True)
class ChainResponse:
    """The exact chain's steady response at one point: ``c[j, m]`` of joint ``j``, harmonic ``m``.

    ``ok`` is False (with ``reason``) when any joint's simulation failed; ``c`` is then nan.
    """

    F: tuple[float, ...]
    Omega: float
    Q0: float
    c: np.ndarray
    ok: bool
    reason: str

    @property
    def amplitude(self) -> np.ndarray:
        """``2 |c_j(1)|`` per joint (rad)."""
        return 2 * np.abs(self.c[:, 1])


def simulate_point(point: tuple[tuple[float, ...], float, float], params: joint.JointParameters = joint.TABLE,
                   inertia: str = "small-angle", **options) -> ChainResponse:
    """Converged steady state of the exact chain at ``point = (F, Omega, Q0)`` (``F``: one tension per joint).

    Module level, so a sweep can ship it: ``sweep(simulate_point, points)``. ``inertia`` as in
    :class:`ExactChain`; ``options`` go to :func:`volterra_sym.simulate_first_order`
    (``rtol``, ``periodic_tol``, ...).
    """
    F, Omega, Q0 = point
    F = tuple(float(f) for f in F)
    if not F or not all(np.isfinite(f) and f > 0 for f in F):
        raise SimulationError(f"`F` must be positive finite tensions (N), one per joint; got {F!r}")
    n, rate = len(F), decay_rate(F, params)
    c = np.full((n, HARMONICS + 1), np.nan + 0j)
    reasons = []
    for j in range(n):
        order = (j, *(i for i in range(n) if i != j))
        rhs = ExactChain(F, float(Omega), float(Q0), order, params, inertia)
        res = simulate_first_order(rhs, 2 * n, float(Omega), decay_rate=rate, harmonics=HARMONICS, Q0=float(Q0),
                              **options)
        if res.ok:
            c[j] = res.c
        else:
            reasons.append(f"joint {j + 1}: {res.reason}")
    return ChainResponse(F, float(Omega), float(Q0), c, not reasons, "; ".join(reasons))
