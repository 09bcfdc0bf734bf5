"""Method 2: local modification with appendant systems (paper Eqs. 19-35).

An *appendant* is any structure with exact M_A, K_A (optionally C_A) whose DOF
are split into interior DOF I and boundary DOF B, each boundary DOF attached
rigidly to one DOF of the host.  At the excitation frequency w its impedance
is Y = -w^2 M_A + i w C_A + K_A (Eq. 36), partitioned as in Eq. 29, and it acts
on the host only through its boundary impedance (Eq. 33, a Schur complement)

    H_BB = Y_BB - Y_BI Y_II^-1 Y_IB.

Several appendants combine into one H over the union of their boundary DOF by
adding their H_BB (Eq. 23).  With R the host receptance, w = (R f)[B] and
G = R[B, B] H, the boundary response solves x_B + G x_B = w (Eq. 25); then
x = R f - R[:, B] H x_B (Eq. 24) and u_I = -Y_II^-1 Y_IB x_B (Eq. 34).

The host is a :class:`~antires_sym.impedance.Receptance`: it solves Z(w) once
for R f and caches every receptance column it is asked for, so coupling other
appendants on the same boundary DOF solves nothing new on the host
(``Receptance.solves`` counts the right-hand sides).  Everything after that is
of boundary-plus-interior size.

The coupled solve here does not form Y_II^-1: it solves the bordered system

    [ I + R_BB sum E^T Y_BB E    R_BB E^T Y_BI ] [x_B]   [w]
    [ Y_IB E                     Y_II          ] [u_I] = [0]

(E maps an appendant's boundary onto the union B; one block row and column per
appendant), which is Eqs. 25 and 30 together.  Eliminating u_I gives Eq. 25,
so the two are the same equations when every Y_II is invertible, and the
bordered form also covers an appendant whose interior resonates at w (a tuned
absorber: Y_II = 0, H_BB unbounded, x_B = 0).  Its determinant is
det(Z_coupled) / det(Z) = det(I + R H) prod det(Y_II): it vanishes exactly
when the coupled structure resonates (Eq. 35), and that raises
:class:`~antires_sym.errors.ResonanceError`.

The coupled natural frequencies come from the assembled coupled structure
(:func:`assemble_coupled`): det(K - lambda M) is, up to a constant, the
polynomial det(I + R H) det(Z) det(Y_II) in lambda = w^2.  Units: lb, ft, s.
"""

from .characteristic import NaturalFrequency, assemble_coupled, characteristic_polynomial, lam, natural_frequencies
from .constructors import MAX_BEAM_ELEMENTS as MAX_BEAM_ELEMENTS
from .constructors import _node_pairs as _node_pairs
from .constructors import absorber, beam, beam_length, point_mass, spring
from .coupling import CoupledResponse, boundary_impedance, combine, couple, is_host
from .coupling import _designs as _designs
from .coupling import union_boundary as union_boundary
from .system import Appendant

# the names imported as themselves are outside __all__: the engines, hosts, search and design import them from here
__all__ = [
    "Appendant",
    "beam",
    "absorber",
    "point_mass",
    "spring",
    "beam_length",
    "boundary_impedance",
    "combine",
    "couple",
    "is_host",
    "CoupledResponse",
    "assemble_coupled",
    "characteristic_polynomial",
    "natural_frequencies",
    "NaturalFrequency",
    "lam",
]
