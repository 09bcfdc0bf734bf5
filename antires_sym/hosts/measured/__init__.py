"""Measured receptances as the host of Methods 2 and 3: model-free design from FRFs.

Methods 2 and 3 need of the host only receptances: R f (the response to the
load) and the columns R[:, B] of the boundary DOF B (paper Eqs. 24-25, 38),
which is exactly what a vibration test measures.  :class:`MeasuredReceptance`
is the engine's host protocol (:func:`antires_sym.methods.appendant.is_host`) over
measured data: ``host.w``, ``host.response()`` = R f, ``host.columns(dofs)`` =
R[:, dofs] and ``host.structure`` (N, DOF labels, ``dof_index``), so that
:func:`~antires_sym.methods.appendant.couple` (Method 2) and
:class:`~antires_sym.methods.design.Design` (Method 3) run on it unchanged, exactly.

The data
--------
:class:`FRFData` holds measured functions R[i, j](f) (response DOF i,
reference DOF j, frequency lines f in Hz), each a receptance, mobility or
accelerance (read by :func:`antires_sym.io.load_frf`).  :meth:`FRFData.at`
takes them at one excitation frequency w (rad/s): the line nearest to
f = w / (2 pi) within a relative ``LINE_TOLERANCE`` (1e-6: files store Hz to
a few digits), else a :class:`~antires_sym.errors.FrequencyLineError` (when a
design needs that function) unless ``interpolate`` says how ("nearest": that line anyway; "linear": linear in f
between the two lines around w / (2 pi), at that frequency rounded to 30
digits).  Mobility H_v = i w R and accelerance H_a = -w^2 R are converted to
receptance explicitly, R = H_v / (i w) = -H_a / w^2, at the design w: the
data are *taken as* the receptances at w, which is the approximation a line
at a distance d (reported) from w / (2 pi) makes.

Exactness, stated honestly
--------------------------
The design is exact *for the data as given*: every value is an exact
rational (decimal text read exactly; a binary double converted exactly, or
rounded to ``digits`` significant digits first), and Methods 2 and 3 run on
them in exact arithmetic.  The data themselves carry measurement error.
:func:`data_sensitivity` gives, for each design, the first-order effect of a
relative error in the data: a relative error eps in every entry used moves
the design's beta (or the coupled response x_k) by at most kappa * eps
relative (the sum over entries of abs(d beta / d R_ij) abs(R_ij) / abs(beta)).

Missing entries raise :class:`~antires_sym.errors.MissingDataError` listing
every missing R[i, j]; reciprocity R[i, j] = R[j, i] (a linear, passive,
reciprocal structure) fills a missing entry only when asked
(``reciprocity=True``).

Examples
--------
>>> from antires_sym.models.chain import beam_chain
>>> from antires_sym.methods.appendant import absorber, couple
>>> from antires_sym.impedance import Receptance
>>> s = beam_chain(2)
>>> data = FRFData.from_structure(s, [60], dofs=(1, 3))     # "measured": exact, at 60 rad/s
>>> host = data.at(60).host(load={"3": 1})
>>> host.structure.labels
('1', '3')
>>> r = couple(host, [absorber(1, 3600, 1)])
>>> r.x[host.structure.dof_number("1") - 1]
0
>>> model = couple(Receptance(s, 60), [absorber(1, 3600, 1)])
>>> r.x[1] == model.x[2]                                    # DOF 3: the same exact number
True
"""

from .frf import FRF, KINDS, LINE_TOLERANCE, FRFData
from .host import MeasuredDOFs, MeasuredReceptance, Receptances
from .host import _mpc as _mpc
from .sensitivity import DataSensitivity, data_sensitivity, several_data_sensitivity
from .sensitivity import _coupled_derivatives as _coupled_derivatives

# the names imported as themselves are outside __all__: the modal host imports them from here
__all__ = ["FRF", "FRFData", "Receptances", "MeasuredDOFs", "MeasuredReceptance", "data_sensitivity",
           "several_data_sensitivity", "DataSensitivity", "LINE_TOLERANCE", "KINDS"]
