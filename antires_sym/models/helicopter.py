"""The 44-DOF elastic line helicopter model (Rutkowski), exactly as in docs/model.md §2.

Rotor: beam elements 1-10 on DOF 2j-1 .. 2j+2, one continuous line of two
blades (R = 25 ft) through the hub at rotor node 6 (DOF 11, 12), with the
centrifugal stiffness of T(r) = m0 Omega^2 (R^2 - r^2)/2.  Fuselage: free-free
beam elements 11-20 on DOF 2j+1 .. 2j+4, symmetric about DOF 33.  Interface: a
10^10 lb/ft spring between DOF 11 and DOF 33 (translation only; numbered
element 21 here, the paper gives it no number).  Load: a unit line load on the
blades.  Units lb, ft, s, slug.

Rotor aerodynamic damping (off by default, as in the paper's design examples)
follows the standard quasi-steady blade-element law for flapping in hover: a
blade section at radius r moving with velocity w' sees an inflow angle
w'/(Omega r), which changes its lift by -(1/2) rho a c (Omega r)^2 w'/(Omega r),
so the blade carries a viscous line damping

    c(r) = rho a c Omega r / 2        (per unit span)

with air density rho, lift-curve slope a and chord c.  The paper does not give
the chord; the default 1.75 ft is an assumption (a typical chord for R = 25 ft),
exposed as a parameter.
"""

from sympy import QQ

from .. import fe
from ..model import Element, Structure
from ..rational import as_rational

__all__ = ["helicopter", "TABLE_1", "PAPER_OMEGA", "PAPER_W", "FUSELAGE_DOFS", "ROTOR_DOFS"]

PAPER_OMEGA = 30
"""Rotor speed of the paper's examples, rad/s."""
PAPER_W = 60
"""Excitation frequency of the paper's examples (2/rev), rad/s."""

ROTOR_DOFS = tuple(range(1, 23))
FUSELAGE_DOFS = tuple(range(23, 45))

# element: (EI1 lb ft^2, EI2 lb ft^2, L ft, m0 slug/ft) -- paper Table 1, as decimal text
TABLE_1 = {
    **{j: ("20000", "0", "5", "0.296") for j in range(1, 11)},
    11: ("1500000", "0", "4", "1"),
    12: ("1500000", "0", "4", "1"),
    13: ("1500000", "3750000", "4", "1"),
    14: ("5250000", "3750000", "4", "16"),
    15: ("9000000", "3750000", "4", "16"),
    16: ("12750000", "-3750000", "4", "16"),
    17: ("9000000", "-3750000", "4", "16"),
    18: ("5250000", "-3750000", "4", "1"),
    19: ("1500000", "0", "4", "1"),
    20: ("1500000", "0", "4", "1"),
}
INTERFACE_SPRING = "1e10"
BLADE_RADIUS = 25


def helicopter(Omega=PAPER_OMEGA, *, damping=False, rho="0.002377", lift_slope="5.73",
               chord="1.75", q=1):
    """Build the 44-DOF helicopter model over QQ.

    Parameters
    ----------
    Omega : rational-like
        Rotor speed, rad/s (paper: 30).  Enters the centrifugal stiffness and,
        with ``damping``, the aerodynamic damping.
    damping : bool
        Add the rotor aerodynamic damping c(r) = rho a c Omega r / 2 (module
        docstring).  The paper's design examples are undamped.
    rho, lift_slope, chord : rational-like
        Air density (slug/ft^3), lift-curve slope (1/rad) and blade chord (ft)
        of the damping law.
    q : rational-like
        Amplitude of the uniform line load on the blades (lb/ft).

    Returns
    -------
    Structure

    Examples
    --------
    >>> s = helicopter()
    >>> s.N, len(s.elements), s.labels[32]
    (44, 21, 'fuselage node 6 w')
    """
    Omega = as_rational(Omega, "rotor speed Omega", positive=True)
    N = 44
    K_parts, M_parts, C_parts, f_parts, elements = [], [], [], [], []
    R = QQ(BLADE_RADIUS)
    for j, (EI1, EI2, L, m0) in TABLE_1.items():
        dofs = (2 * j - 1, 2 * j, 2 * j + 1, 2 * j + 2) if j <= 10 else tuple(range(2 * j + 1, 2 * j + 5))
        idx = [d - 1 for d in dofs]
        Ke, Me = fe.beam_stiffness(EI1, EI2, L), fe.beam_mass(m0, L)
        K_parts.append((idx, Ke))
        M_parts.append((idx, Me))
        if j <= 10:  # rotor: x1 is the signed coordinate of node 1, hub at 0
            Lq = as_rational(L)
            x1 = -R + (j - 1) * Lq
            K_parts.append((idx, fe.geometric_stiffness(*fe.centrifugal_tension(m0, Omega, R, x1, Lq), Lq)))
            f_parts.append((idx, fe.line_load(q, Lq)))
            if damping:
                # r = |x| is linear on each element: r(xi) = r1 + (r2 - r1) xi
                r1, r2 = abs(x1), abs(x1 + Lq)
                c = as_rational(rho, "rho") * as_rational(lift_slope, "lift slope") \
                    * as_rational(chord, "chord") * Omega / 2
                C_parts.append((idx, fe.distributed_damping(c * r1, c * (r2 - r1), Lq)))
        props = (("EI1", as_rational(EI1)), ("EI2", as_rational(EI2)),
                 ("L", as_rational(L)), ("m0", as_rational(m0)))
        elements.append(Element(j, dofs, Ke, Me, props))
    k = fe.spring(INTERFACE_SPRING)
    K_parts.append(([10, 32], k))
    zero2 = fe.assemble(2, [])
    elements.append(Element(21, (11, 33), k, zero2, (("k", as_rational(INTERFACE_SPRING)),), "spring"))
    labels = [f"rotor node {i // 2 + 1} {'w' if i % 2 == 0 else 'theta'}" for i in range(22)]
    labels += [f"fuselage node {i // 2 + 1} {'w' if i % 2 == 0 else 'theta'}" for i in range(22)]
    return Structure(
        M=fe.assemble(N, M_parts),
        K=fe.assemble(N, K_parts),
        f=fe.assemble_vector(N, f_parts),
        C=fe.assemble(N, C_parts) if damping else None,
        labels=tuple(labels),
        elements=tuple(elements),
        name=f"44-DOF helicopter (Omega={Omega} rad/s{', rotor damping' if damping else ''})",
        units="US",
    )
