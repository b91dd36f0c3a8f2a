"""Converged steady response of the two_dof system (issue 12) to two commensurate tones (issue 13).

Run from the project root::

    PYTHONPATH=src .venv/bin/python tests/data/make_two_dof_two_tone_reference.py

The system (unit masses, input on the first), written here as a first-order ``f(t, x)``
independently of :class:`~volterra_sym.PolynomialSystem`::

    y1'' + (c1+c2) y1' - c2 y2' + (k1+k2) y1 - k2 y2 + b y1**2 + a (y1 - y2)**3 = u
    y2'' + c2 (y2' - y1') + k2 (y2 - y1) + a (y2 - y1)**3 = 0
    u = Q1 sin(Omega1 t) + Q2 sin(Omega2 t),  Omega1 = 7 w0,  Omega2 = 11 w0

integrated by :func:`volterra_sym.simulate_system` (``method="converged"``, ``rtol=1e-12``,
``atol=1e-15``, ``periodic_tol=1e-11``) over the common period ``2 pi / w0``, from rest,
once with ``y1`` and once with ``y2`` as the first state (the projected output). The line
``(m1, m2)`` of the two-tone series sits at harmonic ``M = 7 m1 + 11 m2`` of ``w0``; no two
multi-indices of order below 15 share a harmonic, so up to that order the projection
separates the lines. Writes ``tests/data/two_dof_two_tone_reference.npz``: ``c[k, M]``
(output ``k``, harmonic ``M = 0..HARMONICS`` of ``w0``), ``w0``, ``Q1``, ``Q2``,
``periodicity`` (per output), one array per parameter. About 10 s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from volterra_sym import simulate_system

OUT = Path(__file__).resolve().parent / "two_dof_two_tone_reference.npz"
PARAMS = {"k1": 1.0, "k2": 0.6, "c1": 0.1, "c2": 0.08, "a": 0.3, "b": 0.2}
W0, Q1, Q2 = 0.1, 0.04, 0.03
HARMONICS = 24
SETTINGS = {"rtol": 1e-12, "atol": 1e-15, "periodic_tol": 1e-11, "samples_per_period": 256}


def rhs(t: float, x, first: int) -> list[float]:
    """``x = (y_first, y_first', y_other, y_other')``; ``first`` 0 puts ``y1`` first, 1 puts ``y2`` first."""
    k1, k2, c1, c2, a, b = (PARAMS[n] for n in ("k1", "k2", "c1", "c2", "a", "b"))
    (y1, v1, y2, v2) = x if first == 0 else (x[2], x[3], x[0], x[1])
    u = Q1 * np.sin(7 * W0 * t) + Q2 * np.sin(11 * W0 * t)
    a1 = u - ((c1 + c2) * v1 - c2 * v2 + (k1 + k2) * y1 - k2 * y2 + b * y1**2 + a * (y1 - y2) ** 3)
    a2 = -(c2 * (v2 - v1) + k2 * (y2 - y1) + a * (y2 - y1) ** 3)
    return [v1, a1, v2, a2] if first == 0 else [v2, a2, v1, a1]


def decay_rate() -> float:
    """``min(-Re s)`` over the roots of ``det L(s)`` (the slowest linear mode)."""
    k1, k2, c1, c2 = (PARAMS[n] for n in ("k1", "k2", "c1", "c2"))
    p11 = np.array([1.0, c1 + c2, k1 + k2])
    p22 = np.array([1.0, c2, k2])
    p12 = np.array([-c2, -k2])
    det = np.polysub(np.polymul(p11, p22), np.polymul(p12, p12))
    return float(min(-np.roots(det).real))


def main() -> None:
    rate = decay_rate()
    c, periodicity = [], []
    for first in (0, 1):
        res = simulate_system(rhs, 4, W0, decay_rate=rate, harmonics=HARMONICS, args=(first,), **SETTINGS)
        if not res.ok:
            raise SystemExit(f"simulation failed: {res.reason}")
        c.append(res.c)
        periodicity.append(res.periodicity)
        print(f"y{first + 1}: periods={res.periods} periodicity={res.periodicity:.2e} nfev={res.nfev}")
    np.savez(OUT, c=np.array(c), w0=W0, Q1=Q1, Q2=Q2, periodicity=np.array(periodicity),
             **{name: np.array(v) for name, v in PARAMS.items()})
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
