"""Beyond the paper: the joint's amplitude map completed by multi-harmonic balance (issue 14).

The paper's map (Fig. ORF a) is the single-harmonic balance of its Eq. Amplitude; its
Volterra series (Eq. OutputFT) diverges at low frequency and low tension. Here every branch of
the Duffing model's periodic response (stable and unstable, folds) comes from
:func:`volterra_sym.frequency_response`, for the Table's forcing and for ten times it (which
has a bistable zone), checked against simulations of the exact torque; and the validity of each
method is mapped side by side. Modules, one idea each:

``curves``       one multi-harmonic-balance curve per tension, and the curves on a frequency grid.
``simulations``  the cached exact-torque and Duffing simulations (``paper/data/balance_map_sims.npz``).
``exact_fit``    the exact torque itself by the balance, through a fitted odd polynomial (degree 13).
``figures``      the section's figures.
``report``       the section's markdown, every number computed at run time.
``study``        :func:`run_study`, the section "Beyond the paper: the amplitude map by multi-harmonic
                 balance" of ``make paper``.
"""
