"""Sweeps: the antiresonant parameter alpha*(w) or beta*(w) over a range of frequencies.

At each point of a sweep every design -- Method 1 modifications
(:class:`~antires_sym.methods.modification.Modification`) and Method 3 appendants
(:class:`~antires_sym.methods.design.Design`) -- gets its exact response from the
host's receptance at that frequency, and only the requested DOF's numerators
g_k are built, cancelled against Delta and their roots certified and
classified, as by :func:`~antires_sym.methods.modification.antiresonance` at that w.
The host's receptance comes by one of two exact routes:

``solve``
    Z(w) solved once per point (:class:`~antires_sym.impedance.Receptance`:
    R f and the columns every design touches, one elimination), shared by
    all designs and DOF.
``pencil``
    Z = A0 - t A1 along the sweep (t = w^2 for a frequency sweep; for a
    rotor-speed sweep with K(Omega) = K0 + Omega^2 K2 and w = n Omega,
    t = Omega^2 and A1 = n^2 M - K2), so the receptance entries the designs
    and DOF need are adj(Z(t))_ij / det Z(t), polynomials in t built once
    from N + 1 exact solves (:class:`_Pencil`); each point then evaluates
    them (one integer matrix-vector product) on the DOF it needs only, and
    the designs run on that restricted host (:class:`_Restricted`: x_k for
    the kept DOF depends on nothing else; Method 1 takes the entries over
    their one denominator, without a fraction per entry).  The same rationals, so the same
    roots, at a fraction of a solve's cost; chosen for undamped models of at
    most 200 DOF when a sweep has more than 2 (N + 1) points.

The points are independent: they run in batches on the executor of
:mod:`~antires_sym.executor` (serially by default, on local processes with
``workers``, on Dask with ``scheduler``), and Ctrl-C keeps the points finished
(``Interrupted.loci``).  The exact structure (M, K over QQ) is built once for
a frequency sweep; a rotor-speed sweep without the pencil rebuilds it at each
Omega (the centrifugal stiffness depends on Omega).

The result, a :class:`Locus` per (design, DOF), is the locus of the roots in
the (w, p) plane: :meth:`Locus.table` (text), :meth:`Locus.to_dict` (JSON),
:func:`plot_locus` (matplotlib, object-oriented API).  A frequency at which the
host itself resonates (Z(w) singular) is kept in the locus with a note and no
roots.

Examples
--------
>>> from antires_sym.models import helicopter
>>> from antires_sym.methods.modification import Modification
>>> (locus,) = sweep(helicopter(), [Modification((12, 19))], 31, ["59", "60"], dps=6)
>>> [[r.text for r in p.realizable] for p in locus.points]
[['-0.993996', '-0.778979'], ['-0.993563', '-0.760253']]
"""

from ..executor import ProgressBar
from .driver import BATCH_POINTS as BATCH_POINTS
from .driver import _batch as _batch
from .driver import frequencies, sweep, sweep_rotor_speed
from .locus import Locus, LocusPoint, plot_locus
from .routes import _needed as _needed
from .routes import _Pencil as _Pencil
from .routes import _PointHost as _PointHost
from .routes import _Restricted as _Restricted

# the names imported as themselves are outside __all__: the tests import them from here
__all__ = ["LocusPoint", "Locus", "sweep", "sweep_rotor_speed", "frequencies", "ProgressBar", "plot_locus"]
