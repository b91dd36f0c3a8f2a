"""Beyond the paper: a chain of the paper's compliant joints in series (issue 12).

The paper's conclusion names its next step, "a chain of joints, as in the robotic fish". The
modules, one idea each:

:mod:`.model`
    the chain's equations: links, small-angle inertia, fluid damping, forcing on the distal
    link; exact torque and Taylor (Duffing-like) form, as sympy systems;
:mod:`.exact`
    the exact-torque chain in the time domain (the reference);
:mod:`.series`
    the chain's Volterra series on grids from the library's system harmonic program.
"""
