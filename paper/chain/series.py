"""The chain's Volterra series on grids, from the library's system harmonic program.

For the forcing ``Gamma = Q0 sin(Omega t)`` on the distal link, joint ``i``'s steady angle is
``theta_i(t) = sum_m c_i(m) exp(j m Omega t)`` with ``c_i(1) = sum_n c_{i,n}(1)`` over the odd
orders ``n`` (the chain is odd in the angles: even orders vanish). :func:`orders` interprets
:func:`volterra_sym._system_harmonics.system_harmonic_program` of the Duffing-like chain
(:func:`paper.chain.model.duffing_system`) once per ``(n, order)`` on numpy arrays that
broadcast over the tensions and ``Omega``; :func:`amplitude` and :func:`convergence` follow the
single joint's rules (:mod:`paper.duffing_model`): ``2 |c_i(1)|`` truncated at ``order``, and
:func:`volterra_sym.convergence_ratio` of ``|c_{i,n}(1)|`` over the orders
:data:`paper.joint.CONVERGENCE_ORDERS`. :func:`taylor_orders` does the same for the chain with
the exact torque's Taylor polynomial of any degree (:func:`paper.chain.model.polynomial_system`),
whose series truncated at that degree agrees with the exact torque to the next order.

The program is the numeric path for any number of joints; the two-joint chain is generated
(``volterra_sym.generated.joint_chain`` from ``derivations/joint_chain.py``, orders to 21) and
:func:`orders` evaluates that module for it (``generated=False``: the program; the two agree to
rounding, ``tests/test_joint_chain.py``).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Sequence

import numpy as np

from volterra_sym import OMEGA, Q0, convergence_ratio, system_harmonic_program
from volterra_sym.errors import ModelError, OrderError
from volterra_sym.generated import joint_chain

from paper import joint
from paper.chain import model
from paper.chain.model import check_positive_int

__all__ = ["DEFAULT_ORDER", "program", "orders", "amplitude", "convergence", "amplitude_and_convergence",
           "taylor_orders"]

#: Truncation order of the maps: the paper's Eq. OutputFT for one joint.
DEFAULT_ORDER = joint.DEFAULT_ORDER


def _odd_order(order: object) -> int:
    order = check_positive_int(order, "order", error=OrderError, what="a positive odd order")
    if order % 2 == 0:
        raise OrderError(f"`order` must be odd (the chain is odd in the angles: c_n(1) = 0 at even n); got {order}")
    return order


@lru_cache(maxsize=16)
def _program(system, order: int):
    p = getattr(system, "p", 1)
    keys = [(i, n, 1) for i in range(p) for n in range(1, order + 1, 2)]
    return system_harmonic_program(system, order, progress=False).pruned(keys)


def _chain(n: object) -> int:
    n = model.check_joints(n)
    if n < 2:
        raise ModelError(f"`n` must be >= 2 joints here: one joint is the paper's Duffing equation "
                         f"(paper.duffing_model, generated compliant_joint); got {n}")
    return n


def program(n: int, order: int):
    """The pruned program of ``c_{i,k}(1)``, odd ``k <= order``, of the ``n``-joint Duffing-like chain (``n >= 2``)."""
    return _program(model.duffing_system(_chain(n)), _odd_order(order))


def _evaluate(prog, env: dict, p: int, order: int, shape: tuple) -> dict[int, np.ndarray]:
    out = prog.evaluate({k: np.asarray(v) + 0j for k, v in env.items()}, complex)
    zero = np.zeros(shape, complex)
    return {k: np.stack([out.get((i, k, 1), zero) + zero for i in range(p)]) for k in range(1, order + 1, 2)}


def _broadcast(F: Sequence, Omega) -> tuple[list[np.ndarray], np.ndarray]:
    arrays = np.broadcast_arrays(*(np.asarray(f, dtype=float) for f in F), np.asarray(Omega, dtype=float))
    return list(arrays[:-1]), arrays[-1]


def _generated_orders(Fs: list[np.ndarray], Om: np.ndarray, order: int, params: joint.JointParameters,
                      Q0_value: float) -> dict[int, np.ndarray]:
    c = joint_chain.harmonic_orders(Om, Fs[0], Fs[1], params.r, params.d, params.K, params.I, params.zeta_I, Q0_value,
                                    order=order)
    return {k: c[:, k - 1] for k in range(1, order + 1, 2)}


def orders(F: Sequence, Omega, order: int = DEFAULT_ORDER, params: joint.JointParameters = joint.TABLE,
           Q0_value: float | None = None, *, generated: bool = True) -> dict[int, np.ndarray]:
    """``k -> c_{:,k}(1)``, odd ``k <= order``: shape ``(n, *broadcast)``, joint ``i`` in row ``i``.

    ``F`` holds one tension array per joint (N), ``Omega`` in rad/s; ``Q0_value`` is the
    specific forcing (rad/s^2, default the Table's ``Q0 I / I``). Two joints evaluate the
    generated module ``volterra_sym.generated.joint_chain`` (``generated=False``: the program,
    as for any other number of joints).
    """
    Fs, Om = _broadcast(F, Omega)
    n = _chain(len(Fs))
    order = _odd_order(order)
    Q0_value = params.Q0 if Q0_value is None else Q0_value
    if n == 2 and generated:
        return _generated_orders(Fs, Om, order, params, Q0_value)
    ks, As = model.duffing_symbols(n)
    env = {OMEGA: Om, Q0: Q0_value, model.ZETA: params.zeta}
    for i, Fi in enumerate(Fs):
        env[ks[i]], env[As[i]] = joint.duffing_coefficients(Fi, params)
    return _evaluate(program(n, order), env, n, order, Om.shape)


def amplitude(F: Sequence, Omega, order: int = DEFAULT_ORDER, params: joint.JointParameters = joint.TABLE,
              Q0_value: float | None = None) -> np.ndarray:
    """``2 |c_i(1)|`` (rad) per joint, the series truncated at ``order``: shape ``(n, *broadcast)``."""
    return 2 * np.abs(sum(orders(F, Omega, order, params, Q0_value).values()))


def _rho(c: dict[int, np.ndarray], conv_orders: tuple[int, int]) -> np.ndarray:
    lo, hi = conv_orders
    rows = np.stack([np.abs(c[k]) if k in c else np.zeros(c[1].shape) for k in range(1, hi + 1)])
    return np.stack([convergence_ratio(rows[:, i], tuple(range(lo, hi + 1, 2))) for i in range(rows.shape[1])])


def convergence(F: Sequence, Omega, params: joint.JointParameters = joint.TABLE,
                conv_orders: tuple[int, int] = joint.CONVERGENCE_ORDERS) -> np.ndarray:
    """Convergence indicator ``rho`` per joint (< 1: the series converges), shape ``(n, *broadcast)``."""
    return _rho(orders(F, Omega, conv_orders[1], params), conv_orders)


def amplitude_and_convergence(F: Sequence, Omega, order: int = DEFAULT_ORDER,
                              params: joint.JointParameters = joint.TABLE,
                              conv_orders: tuple[int, int] = joint.CONVERGENCE_ORDERS) -> tuple[np.ndarray, np.ndarray]:
    """:func:`amplitude` at ``order`` and :func:`convergence`, from one evaluation of the series."""
    order = _odd_order(order)
    c = orders(F, Omega, max(order, conv_orders[1]), params)
    return 2 * np.abs(sum(v for k, v in c.items() if k <= order)), _rho(c, conv_orders)


def taylor_orders(F: Sequence[float], Omega: float, degree: int, Q0_values: Sequence[float],
                  params: joint.JointParameters = joint.TABLE) -> dict[int, np.ndarray]:
    """``k -> c_{:,k}(1)`` of the chain with the exact torque's Taylor polynomial of degree ``degree``, per ``Q0``.

    The model is :func:`paper.chain.model.polynomial_system` at the coefficients
    :func:`paper.chain.model.polynomial_substitutions` (the same as the library's
    ``taylor=degree`` expansion, :func:`paper.chain.model.taylor_system`). Returns arrays of
    shape ``(n, len(Q0_values))``; truncated at ``k <= degree`` the series matches the exact
    torque's to order ``degree + 2`` in ``Q0``.
    """
    n = _chain(len(F))
    degree = _odd_order(degree)
    numbers = {joint.I_SYM: params.I, joint.K: params.K, joint.EPS: params.eps, joint.RD: params.rd,
               **{Fs: float(f) for Fs, f in zip(model.tensions(n), F)}}
    Qs = np.asarray(Q0_values, dtype=float)
    env = {OMEGA: np.full(Qs.shape, float(Omega)), Q0: Qs, model.ZETA: params.zeta}
    env.update({g: float(expr.subs(numbers)) for g, expr in model.polynomial_substitutions(n, degree).items()})
    return _evaluate(_program(model.polynomial_system(n, degree), degree), env, n, degree, Qs.shape)
