"""Modal models as the host of Methods 2 and 3: design on the modes of a large FE model or a modal test.

A finite-element model of 10^4-10^6 DOF, or a modal test, reaches the
designer as its modes: eigenvalues lambda_r = w_r^2 (rad^2/s^2), shapes phi_r
(mass-normalised, phi_r^T M phi_r = 1) at the DOF of interest, perhaps modal
damping ratios zeta_r.  The receptance they define is

    R(w) = sum_r phi_r phi_r^T / (w_r^2 - w^2 + 2 i zeta_r w_r w) + R_res(w),      (M1)

the modal superposition of the paper's R = Z^-1 (Eqs. 2-4: with every mode,
Phi^T M Phi = I and Phi^T K Phi = Lambda give Z^-1 = Phi (Lambda - w^2 I)^-1
Phi^T exactly), plus an optional residual for the modes left out:

- a residual flexibility F (the *upper residual* of the modes above the
  band, constant in w): R_res = F;
- or a residual stiffness and mass pair K_R, M_R (ME'scope's upper and lower
  residuals): R_res = K_R^-1 - M_R^-1 / w^2 (per DOF when given as vectors,
  the inverse matrices when given as matrices).

Methods 2 and 3 need of the host only R f and the receptance columns of the
boundary DOF (paper Eqs. 24-25, 38), so :class:`ModalReceptance` is the host
protocol of :func:`antires_sym.methods.appendant.is_host` over the modes: it computes
(M1) *only at the DOF the design touches* (its boundary, its target DOF and
the load), exactly, and ``couple`` (Method 2), ``Design``/``design_appendant``
(Method 3), :func:`antires_sym.multi.solve` and :func:`antires_sym.search.search`
run on it unchanged.  It is a :class:`~antires_sym.hosts.measured.MeasuredReceptance`
whose entries are synthesised from the modes on demand instead of read from a
file, so every command that takes ``--frf`` takes ``--modes`` as well.

Exactness, stated honestly
--------------------------
Every input number is an exact rational: decimal text read exactly, a binary
double converted exactly (or rounded to ``digits`` significant digits first,
as :func:`antires_sym.io.float_to_rational` does for every reader of the
package).  (M1) is then evaluated exactly over QQ (undamped) or the Gaussian
rationals (damped), so a design is *exact for the modal model as given*:

- with every mode of a model kept (and no residual), R is exactly the model's
  Z^-1, and a design equals the one on the full M, K model, ``==`` (tests);
- with modes left out, the design is exact for the truncated model (M1).
  :meth:`ModalReceptance.summary` states the truncation: the highest mode kept
  against w, and whether a residual was used;
  :meth:`ModalReceptance.data_sensitivity` gives the first-order effect of a
  relative error in the modal data (eigenvalues, shapes, damping, residual)
  and the change of the design when the residual term is left out.
- The damped term 2 zeta_r w_r needs w_r = sqrt(lambda_r): it is exact when
  lambda_r is the square of a rational, else sqrt(lambda_r) is taken
  correctly rounded to :data:`SQRT_DIGITS` significant digits (stated in the
  summary).

What it will not do
-------------------
Method 1 scales elements of the model's element table, which a modal model
no longer has: a Method 1 group is refused by name; a point mass, a spring
or an absorber (appendants) at the DOF is the modal-model way to change it.
A beam appendant needs the distance between its end nodes (``length=``).

Examples
--------
A two-DOF model with rational modes: every mode kept, the modal host gives
the same exact receptances as the model's M and K.

>>> from antires_sym.methods.appendant import absorber, couple
>>> from antires_sym.impedance import Receptance
>>> model = ModalModel([100, 400], [["1/2", "1/3"], ["1/2", "-1/3"]])
>>> s = model.to_structure({"2": 1})                    # M = Phi^-T Phi^-1, K = Phi^-T Lambda Phi^-1
>>> host = model.host(60, {"2": 1})
>>> couple(host, [absorber(2, 3600, 1)]).x == couple(Receptance(s, 60), [absorber(2, 3600, 1)]).x
True
>>> host.columns([1]).to_list() == Receptance(s, 60).columns([1]).to_list()
True
"""

from .candidates import coupled_natural_frequencies, coupled_structure, modal_candidates, search
from .data import SQRT_DIGITS, Truncation
from .host import _METHOD1 as _METHOD1
from .host import ModalDOFs, ModalReceptance, ModalSensitivity
from .model import ALL_ROWS, ModalModel

# the names imported as themselves are outside __all__: the CLI's --modes refusal of Method 1 imports it from here
__all__ = ["ModalModel", "ModalReceptance", "ModalDOFs", "ModalSensitivity", "Truncation", "modal_candidates",
           "search", "coupled_structure", "coupled_natural_frequencies", "SQRT_DIGITS", "ALL_ROWS"]
