"""The compliant joint's Duffing model on (F, Omega) grids: Volterra series, harmonic balance, simulation.

Used by :mod:`paper.reproduce` and ``tests/test_paper_reproduction.py``. Volterra
amplitudes and the convergence indicator come from the generated module
``volterra_sym.generated.compliant_joint`` (``make derive``); :func:`volterra_orders`
and :func:`convergence_engine` compute the same from the engine's harmonic program
(the cross-check in ``tests/test_joint.py``). Harmonic balance is
``volterra_sym.balance``; simulations of :func:`paper.joint.simulate_point` run
through ``volterra_sym.sweep``.

Physical variables: ``F`` in newtons, ``Omega`` in rad/s, amplitudes in radians.
"""

from __future__ import annotations

import functools
from typing import Sequence

import numpy as np
import sympy as sp

from volterra_sym import OMEGA, Q0, PolynomialODE, SweepResult, convergence_ratio, harmonic_program, sweep
from volterra_sym.balance import HarmonicBalance, line_of_maxima
from volterra_sym.generated import compliant_joint

from paper import joint
from paper.joint import CONVERGENCE_ORDERS

__all__ = ["DUFFING", "duffing_params", "volterra_orders", "volterra_amplitude", "convergence",
           "convergence_engine", "hb_solution", "hb_amplitude", "hb_line_of_maxima", "simulate_points"]

_t = sp.Symbol("t")
_y, _u = sp.Function("y")(_t), sp.Function("u")(_t)
_zeta, _k, _a = sp.symbols("zeta k a")
#: The paper's Eq. DuffingO, per unit inertia: theta'' + zeta theta' + k theta + a theta^3 = Gamma.
DUFFING = PolynomialODE(_y.diff(_t, 2) + _zeta * _y.diff(_t) + _k * _y + _a * _y**3 - _u, _y, _u)


def duffing_params(F, params: joint.JointParameters = joint.TABLE) -> dict[str, np.ndarray]:
    """``{"k", "a", "zeta"}`` of the Duffing model at tension ``F`` (N)."""
    k, a = joint.duffing_coefficients(np.asarray(F, dtype=float), params)
    return {"k": k, "a": a, "zeta": np.asarray(params.zeta)}


@functools.lru_cache(maxsize=8)
def _program(order: int):
    return harmonic_program(DUFFING, order).pruned([(n, 1) for n in range(1, order + 1, 2)])


def volterra_orders(F, Omega, order: int, params: joint.JointParameters = joint.TABLE) -> dict[int, np.ndarray]:
    """``n -> c_n(1)`` (complex, broadcast over ``F`` and ``Omega``) for odd ``n <= order``."""
    F, Omega = np.broadcast_arrays(np.asarray(F, float), np.asarray(Omega, float))
    p = duffing_params(F, params)
    env = {OMEGA: Omega + 0j, Q0: complex(params.Q0), _k: p["k"] + 0j, _a: p["a"] + 0j,
           _zeta: complex(params.zeta)}
    out = _program(order).evaluate(env, const=complex)
    return {n: np.broadcast_to(out[(n, 1)], F.shape) for n in range(1, order + 1, 2)}


def _table_kwargs(params: joint.JointParameters) -> dict[str, float]:
    return {"r": params.r, "d": params.d, "K": params.K, "I": params.I, "zeta_I": params.zeta_I,
            "Q0_I": params.Q0_I}


def volterra_amplitude(F, Omega, order: int = 7, params: joint.JointParameters = joint.TABLE) -> np.ndarray:
    """First-harmonic amplitude ``2 |sum_{n <= order} c_n(1)|`` (rad) of the Duffing model (generated code)."""
    return compliant_joint.amplitude(F, Omega, order=order, **_table_kwargs(params))


def convergence(F, Omega, params: joint.JointParameters = joint.TABLE, orders: tuple[int, int] = CONVERGENCE_ORDERS):
    """Convergence indicator of the generated module (see :func:`convergence_engine`)."""
    return compliant_joint.convergence(F, Omega, orders=orders, **_table_kwargs(params))


def convergence_engine(F, Omega, params: joint.JointParameters = joint.TABLE,
                       orders: tuple[int, int] = CONVERGENCE_ORDERS):
    """Convergence indicator of ``c(1)`` from the engine: :func:`volterra_sym.convergence_ratio`.

    The Volterra series of ``c(1)`` is a power series in ``Q0`` (only odd powers);
    ``rho`` estimates ``Q0 / R`` with ``R`` its radius of convergence: the largest root
    ratio from the two lowest of the odd orders ``M..N`` (default 11..21) to every later
    one, so a single near-cancelling order cannot make it dip. ``rho < 1``: the
    truncated series converges; ``rho > 1``: it diverges. ``orders = (M, N)`` with
    ``M < N`` (:data:`paper.joint.CONVERGENCE_ORDERS`).
    """
    M, N = orders
    c = volterra_orders(F, Omega, N, params)
    shape = next(iter(c.values())).shape
    rows = np.stack([np.abs(c[n]) if n in c else np.zeros(shape) for n in range(1, N + 1)])
    return convergence_ratio(rows, tuple(range(M, N + 1, 2)))


@functools.lru_cache(maxsize=1)
def _hb() -> HarmonicBalance:
    return HarmonicBalance(DUFFING)


def hb_solution(F, Omega, params: joint.JointParameters = joint.TABLE):
    """Every harmonic-balance root with its slow-flow stability (``BalanceSolution``)."""
    p = duffing_params(F, params)
    return _hb().solve(Omega, params.Q0, **p)


def hb_amplitude(F, Omega, params: joint.JointParameters = joint.TABLE, branch: str = "max-stable") -> np.ndarray:
    """Stable harmonic-balance amplitude (rad); ``branch`` as in ``HarmonicBalance.amplitude``."""
    return _hb().amplitude(Omega, params.Q0, branch=branch, **duffing_params(F, params))


def hb_line_of_maxima(Omega_values, bounds: tuple[float, float], params: joint.JointParameters = joint.TABLE,
                      branch: str = "max-stable", grid: int = 200):
    """For each ``Omega``, the tension maximising the stable HB amplitude (optimiser-refined)."""
    fn = _hb().controlled(lambda F: dict(zip(("k", "a"), joint.duffing_coefficients(F, params))),
                          params.Q0, branch=branch, zeta=params.zeta)
    return line_of_maxima(fn, Omega_values, bounds, grid=grid)


def simulate_points(points: Sequence[tuple[str, float, float, str]], *, executor=None, progress: bool = True,
                    params: joint.JointParameters = joint.TABLE, desc: str | None = None) -> SweepResult:
    """Simulate ``(model, F, Omega, method)`` points through :func:`volterra_sym._sweep.sweep`.

    ``model`` in {"exact", "duffing"}; ``executor`` as in ``sweep`` (default local
    processes). Failed integrations come back as ``SimulationResult(ok=False, reason=...)``,
    exceptions as ``PointError`` entries of the ``SweepResult``; nothing is dropped.
    """
    return sweep(functools.partial(joint.simulate_point, params=params), list(points), executor=executor,
                 progress=progress, desc=desc)
