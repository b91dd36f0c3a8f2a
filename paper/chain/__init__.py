"""Beyond the paper: a chain of the paper's compliant joints in series (issue 12).

The paper's conclusion names its next step, "a chain of joints, as in the robotic fish". The
modules, one idea each:

:mod:`.model`
    the chain's equations: rod links, small-angle inertia, fluid damping, forcing on the distal
    link; exact torque, the library's Taylor expansion and the polynomial (Duffing-like) form;
:mod:`.exact`
    the exact-torque chain in the time domain (the reference; also with the rods' full inertia);
:mod:`.series`
    the chain's Volterra series on grids: the generated ``joint_chain`` module (two joints) or
    the library's system harmonic program (any number);
:mod:`.maxima`
    the line of maxima: the tensions maximising one joint's amplitude at each frequency;
:mod:`.references`
    the cached exact-torque simulations (``paper/data/chain_reference.npz``) and the script
    that makes them;
:mod:`.checks`
    the series against those simulations: agreement, ``Q0**(N+2)`` truncation, inertia;
:mod:`.figures`, :mod:`.study`
    figures; ``run_study(out_dir, quick=False)`` writes them with ``chain.json`` and the report
    section ``chain.md`` (``python -m paper.chain.study --out DIR``), appended by ``make paper``.
"""
