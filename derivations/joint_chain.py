"""A chain of two compliant joints of Carbajal et al. in series (issue 12), forced on the distal link.

Per unit inertia, in the joint deflections ``theta1`` (proximal, base to link 1) and
``theta2`` (distal, link 1 to link 2):

``8 theta1'' + 5/2 theta2'' + zeta (2 theta1' + theta2') + k1 theta1 + a1 theta1**3 = Gamma``,
``5/2 theta1'' + theta2'' + zeta (theta1' + theta2') + k2 theta2 + a2 theta2**3 = Gamma``,

with ``Gamma = Q0 sin(Omega t)`` and ``k_i = kappa(F_i)/I``, ``a_i = alpha(F_i)/I`` the Taylor
coefficients of the paper's exact torque at tension ``F_i``, *derived* by :mod:`paper.joint`
(the library's ``taylor=3`` expansion of the exact chain gives the same model:
``tests/test_joint_chain.py``). The links are uniform rods with the paper's inertia ``I``
about their proximal joint, the fluid damping ``zeta I`` acts on each link's absolute
rotation, and the inertia is the small-angle one (the neglected terms are named in
:mod:`paper.chain.model`, which builds the system). Needs the project root on the import
path (``python -m volterra_sym derive`` from there).
"""

import sympy as sp

from paper import joint
from paper.chain import model
from volterra_sym import Derivation

_subs = {str(k): v for k, v in model.duffing_substitutions(2).items()}
_I, _zeta_I = sp.symbols("I zeta_I", real=True)
_subs["zeta"] = _zeta_I / _I

DERIVATION = Derivation(
    name="joint_chain",
    ode=model.duffing_system(2),
    orders=21,
    harmonics=(1,),
    source="J. P. Carbajal, R. Bayma, M. Ziegler, Z.-Q. Lang, 'Modeling and frequency domain analysis of "
    "nonlinear compliant joints for a passive dynamic swimmer' (Eqs. Torque, Taylor, DuffingO, Table 1), "
    "extended to the chain of joints its conclusion names (issue 12 of volterra_sym)",
    description="Two compliant joints of a robot fish in series: link 1 hinged to a fixed base by joint 1, "
    "link 2 to link 1 by joint 2, each joint the paper's rotational spring (stiffness K, lever arms r, d) "
    "with its own tension F1, F2, in its cubic Taylor approximation; uniform-rod links of inertia I about "
    "their proximal joints (small-angle inertia), fluid damping zeta_I on each link's absolute rotation, "
    "and the specific forcing torque Gamma = Q0 sin(Omega t) on the distal link. Outputs theta1 "
    "(proximal joint) and theta2 (distal joint), rad.",
    arguments=(
        "Omega",
        "F1",
        "F2",
        ("r", joint.TABLE.r),
        ("d", joint.TABLE.d),
        ("K", joint.TABLE.K),
        ("I", joint.TABLE.I),
        ("zeta_I", joint.TABLE.zeta_I),
        ("Q0", joint.TABLE.Q0),
    ),
    substitutions=_subs,
    argument_docs={
        "Omega": "Forcing frequency Omega (rad/s) of Gamma = Q0 sin(Omega t); > 0.",
        "F1": "Tension F1 (N) of the proximal joint (base to link 1); > 0.",
        "F2": "Tension F2 (N) of the distal joint (link 1 to link 2); > 0.",
        "r": "Lever distance r (m) of both joints (Table: 20.24 +- 0.02 mm).",
        "d": "Lever distance d (m) of both joints, d > r (Table: 27.68 +- 0.02 mm).",
        "K": "Spring stiffness K (N/m) of both joints (Table: 81 +- 1 N/m).",
        "I": "Moment of inertia I (kg m^2) of each link about its proximal joint (Table: (3.1 +- 0.1) 1e-5).",
        "zeta_I": "Fluid damping coefficient zeta*I (N m s) of each link's absolute rotation (Table: 2.2e-4).",
        "Q0": "Specific forcing amplitude Q0 (rad/s^2): the torque on the distal link is I Q0 sin(Omega t) "
        "(Table: Q0 I = 1e-4 N m, Q0 = 3.226).",
    },
)
