"""Converged steady responses of two_dof under two tones at three amplitude scales (issue 21).

Run from the project root::

    PYTHONPATH=src .venv/bin/python tests/data/make_two_dof_two_tone_amplitudes.py

The system, parameters, frequencies (``Omega1 = 7 w0``, ``Omega2 = 11 w0``) and solver
settings are those of ``make_two_dof_two_tone_reference.py`` (its ``rhs`` is reused); the
amplitudes are ``s (Q1, Q2)`` for the scales ``s`` in ``SCALES``. Writes
``tests/data/two_dof_two_tone_amplitudes.npz``: ``c[j, k, M]`` (scale ``j``, output ``k``,
harmonic ``M = 0..HARMONICS`` of ``w0``), ``scales``, ``w0``, ``Q1``, ``Q2`` (at ``s = 1``),
``periodicity[j, k]``, one array per parameter. About 30 s.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from volterra_sym import simulate_system

HERE = Path(__file__).resolve().parent
OUT = HERE / "two_dof_two_tone_amplitudes.npz"
SCALES = (0.5, 1.0, 2.0)

_spec = importlib.util.spec_from_file_location("_reference", HERE / "make_two_dof_two_tone_reference.py")
ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref)


def main() -> None:
    rate = ref.decay_rate()
    Q1, Q2 = ref.Q1, ref.Q2
    c, periodicity = [], []
    for s in SCALES:
        ref.Q1, ref.Q2 = s * Q1, s * Q2  # rhs reads the module's amplitudes
        row, per = [], []
        for first in (0, 1):
            res = simulate_system(ref.rhs, 4, ref.W0, decay_rate=rate, harmonics=ref.HARMONICS, args=(first,),
                                  **ref.SETTINGS)
            if not res.ok:
                raise SystemExit(f"simulation failed at scale {s}: {res.reason}")
            row.append(res.c)
            per.append(res.periodicity)
            print(f"s={s} y{first + 1}: periods={res.periods} periodicity={res.periodicity:.2e} nfev={res.nfev}")
        c.append(row)
        periodicity.append(per)
    np.savez(OUT, c=np.array(c), scales=np.array(SCALES), w0=ref.W0, Q1=Q1, Q2=Q2,
             periodicity=np.array(periodicity), **{name: np.array(v) for name, v in ref.PARAMS.items()})
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
