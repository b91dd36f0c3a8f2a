"""The compliant-joint paper, reproduced: a client of volterra_sym, not part of it.

Carbajal, Bayma, Ziegler & Lang, "Modeling and frequency domain analysis of nonlinear
compliant joints for a passive dynamic swimmer" (``/work/shared/paper`` holds the TeX).
Run ``python -m paper.reproduce --out build/paper`` (``make paper``) from the project
root. The modules, one idea each:

``paper.joint``          the joint: exact torque (Eq. Torque), the Table's values, Taylor
                         coefficients derived by sympy, the tensions F_*, F_0, F_3.
``paper.printed``        every formula as the paper prints it (nothing corrected).
``paper.duffing_model``  the joint's Duffing model on (F, Omega) grids: generated Volterra
                         evaluators, harmonic balance, simulations of the exact torque.
``paper.checks``         one verdict per printed claim (printed vs derived, with evidence).
``paper.figures``        the paper's figures redrawn (matplotlib).
``paper.reproduce``      the command line that writes figures, ``checks.json`` and ``report.md``.

The joint's generated module ``volterra_sym.generated.compliant_joint`` is derived by
``derivations/compliant_joint.py`` from :mod:`paper.joint`, with the physical-argument
checks of ``derivations/compliant_joint.py.jinja`` and the library's generic
harmonic-balance extra (:func:`volterra_sym.balance.balance_extra`).
"""
