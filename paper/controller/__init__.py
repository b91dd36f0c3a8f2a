"""Beyond the paper: a tension controller that keeps the compliant joint on its line of maxima (issue 15).

The paper's conclusion proposes adjusting the spring tension ``F`` to a slowly varying
forcing frequency so that the joint keeps taking the most energy from the forcing, by
direct calculation from its results, and checking adaptive frequency oscillators against
them. The modules, one idea each:

:mod:`.plant`
    the exact-torque joint (paper Eq. Torque) with a first-order saturating tension
    actuator, batch fixed-step RK4, and steady states at fixed ``(Omega, F)``;
:mod:`.schedule`
    the line of maxima from the generated evaluators, with validity, as an interpolant;
:mod:`.estimators`
    the adaptive frequency oscillator and the zero-crossing baseline;
:mod:`.closed_loop`
    forcing scenarios (chirp, smooth random walk), extremum seeking, the closed-loop batch;
:mod:`.optimum`
    the exact-torque quasi-static optimum, the check of the schedule, and the scores;
:mod:`.figures`, :mod:`.study`
    figures; ``run_study(out_dir, quick=False)`` writes them with ``controller.json`` and
    the report section ``controller.md`` (``python -m paper.controller.study --out DIR``).

The joint's torque and Table come from one import, in :mod:`.plant`.
"""
