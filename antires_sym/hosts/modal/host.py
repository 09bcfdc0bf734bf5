"""The modal host of Methods 2 and 3: (M1) evaluated at the DOF a design touches only.

:class:`ModalReceptance` is a :class:`~antires_sym.hosts.measured.MeasuredReceptance` whose entries
(:class:`_Entries`) are synthesised from the modes on demand; :class:`ModalDOFs` is its view of the DOF,
:class:`ModalSensitivity` the effect of errors in the modal data, and :class:`_ModalBatchHost` the host of
one batch of :func:`antires_sym.search.search`.
"""

from collections.abc import Mapping
from dataclasses import dataclass

import mpmath
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from ...errors import NotSupportedError, UnknownDOFError
from ...rational import as_rational
from ...search.evaluate import _BatchHost
from ..measured import (
    DataSensitivity,
    MeasuredDOFs,
    MeasuredReceptance,
    Receptances,
    _coupled_derivatives,
    _mpc,
)
from .data import SQRT_DIGITS, Truncation


class _Entries(Mapping):
    """R[i, j] of a modal model at w, by label pair, computed on first use and kept."""

    def __init__(self, model, w, residual):
        self.model, self.w, self.residual = model, w, residual
        self._factors = None
        self._done = {}

    def factors(self):
        if self._factors is None:
            self._factors = self.model.modal_factors(self.w)
        return self._factors

    def __contains__(self, key):
        try:
            i, j = key
        except (TypeError, ValueError):
            return False
        return i in self.model._index and j in self.model._index

    def __getitem__(self, key):
        if key in self._done:
            return self._done[key]
        if key not in self:
            raise KeyError(key)
        i, j = (self.model._index[x] for x in key)
        other = (key[1], key[0])
        v = self._done[other] if other in self._done else \
            self.model.entry(i, j, self.factors(), self.w, self.residual)  # R is symmetric
        self._done[key] = v
        return v

    def __iter__(self):
        return iter(list(self._done))

    def __len__(self):
        return len(self._done)


@dataclass(frozen=True)
class _ModalReceptances(Receptances):
    """Receptances of a modal model at one w: every pair exists, computed on demand (:class:`_Entries`)."""

    @property
    def complex(self):
        return self.origin.damped

    def label(self, dof):
        return self.origin.labels[self.origin.index(dof)]

    def missing(self, rows, columns, reciprocity=False):
        return []

    def source(self, i, j, reciprocity=False):
        return (i, j) if (i, j) in self.entries else None

    def check_lines(self, pairs):
        return None

    def complete_rows(self, columns, reciprocity=False):
        return self.dofs


class ModalDOFs(MeasuredDOFs):
    """The ``structure`` of a modal host: its DOF (the ones the design touches), labels, name.

    Also what :func:`antires_sym.search.search` needs of a host without
    matrices: no M, K or element table (the spill-over guard and Method 1
    refuse it by name), the load ``f`` on its DOF, and :meth:`batch_host`.
    """

    M = K = C = None

    def __init__(self, data, rows, reciprocity, needed, load=None):
        super().__init__(data, rows, reciprocity, needed)
        self.model = data.origin
        from ...units import Units

        self.units = Units.of(getattr(self.model, "units", "none") or "none")
        self._load = dict(load or {})

    @property
    def f(self):
        return DomainMatrix([[self._load.get(lab, QQ(0))] for lab in self.labels], (self.N, 1), QQ)

    def dof_number(self, dof):
        """The host's 1-based DOF of a DOF given by label or by its number in the modal model."""
        lab = self.data.label(dof)
        if lab not in self._pos:
            raise UnknownDOFError(f"DOF {lab} of {self.name} is not a DOF of this design's host (the DOF it "
                                  f"touches: {', '.join(self.labels[:8])}{', ...' if self.N > 8 else ''}); the "
                                  "host of a large modal model holds only the DOF of the design's appendants, "
                                  "targets and load")
        return self._pos[lab]

    def element(self, n):
        from ...errors import UnknownElementError

        raise UnknownElementError(f"{self.name} is a modal model: it has no element table, so element {n} (a "
                                  "Method 1 change) does not exist; change the structure with a point mass, a "
                                  "spring or an absorber at the DOF (Method 3)")

    def modification_matrix(self, *args, **kwargs):
        raise NotSupportedError(_METHOD1)

    def batch_host(self, w, need, max_megabytes=None):
        """The search's host of one batch at w (:class:`_ModalBatchHost`)."""
        return _ModalBatchHost(self, w, need)


_METHOD1 = ("a modal model has no element table: Method 1 (--elements, --group) scales elements it no longer "
            "has; change it with a point mass, a spring or an absorber at the DOF (--point-mass, --spring, "
            "--absorber: Method 2 or 3)")


class ModalReceptance(MeasuredReceptance):
    """The host protocol over a modal model's receptances (module docstring, Eq. M1).

    ``response()`` is R f and ``columns(dofs)`` is R[:, dofs] on the host's
    DOF, each entry synthesised exactly from the modes on first use (no
    solve); :meth:`at` is the same host at another w (``antires solve``'s
    targets at several frequencies), :meth:`without_residual` the same
    without the residual term, :meth:`summary` what the design is exact for.
    """

    def __init__(self, data, rows, load, reciprocity=False, *, needed=None, residual=True):
        super().__init__(data, rows, load, reciprocity, needed=needed)
        self.model = data.origin
        self.residual = residual
        self.structure = ModalDOFs(data, rows, reciprocity, list(needed or load), load=self.load)

    def at(self, w):
        """The same host (rows, load) at another excitation frequency w."""
        return ModalReceptance(self.model.at(w, residual=self.residual), self.structure.labels, self.load,
                               needed=self.structure._needed, residual=self.residual)

    def without_residual(self):
        """The same host without the residual term (the truncated modes alone)."""
        return ModalReceptance(self.model.at(self.w, residual=False), self.structure.labels, self.load,
                               needed=self.structure._needed, residual=False)

    def truncation(self):
        return self.model.truncation(self.w)

    def summary(self):
        """One paragraph: what the design is exact for, the truncation, and how the numbers were read."""
        m = self.model
        damp = ""
        if m.damped:
            damp = ("; modal damping, 2 zeta_r w_r exact" if m.damping_exact else
                    f"; modal damping, w_r = sqrt(lambda_r) taken to {SQRT_DIGITS} digits in 2 zeta_r w_r")
        res = "" if self.residual else " (residual left out)"
        return (f"exact for the modal model as given: {m.name} ({m.conversion}), receptances at "
                f"{self.structure.N} DOF synthesised from its modes{res}; truncation: {self.truncation().text()}"
                f"{damp}")

    def modal_json(self):
        """The --modes block of the JSON output."""
        return {"modes": self.model.n_modes, "model_dofs": self.model.n_dof, "truncation": self.truncation().to_dict(),
                "residual_used": self.residual, "damped": self.model.damped}

    # -- sensitivity to the modal data ------------------------------------------------------

    def data_sensitivity(self, appendants, dof, *, beta=None, designed=0, dps=30):
        """First-order effect of a relative error in the modal data on a design (a :class:`ModalSensitivity`).

        The derivatives with respect to the receptance entries R_ij used
        (:func:`antires_sym.hosts.measured.data_sensitivity`, derived there) are
        carried to the modal data by the chain rule through (M1), with
        d_r = lambda_r - w^2 + 2 i zeta_r w_r w:

            dR_ij/dlambda_r = -phi_ir phi_jr / d_r^2 (1 + i zeta_r w / w_r),
            dR_ij/dphi_ir = phi_jr / d_r (twice for i = j),
            dR_ij/dzeta_r = -2 i w_r w phi_ir phi_jr / d_r^2,

        and each residual entry enters R_ij with derivative 1.  The bound is
        sum over the data e of abs(dq/de) abs(e): a relative error eps in
        every eigenvalue, shape entry, damping ratio and residual entry used
        moves q by at most that times eps.  For a Method 3 root beta it also
        gives the beta of the same design without the residual term (the
        change the residual makes), when a residual is given; for a coupled
        response (Method 2), x_k without the residual.
        """
        from ...methods.appendant import _designs

        apps = list(_designs(appendants))
        with mpmath.workdps(dps + 10):
            if beta is None:
                q, grads, _, klab = _coupled_derivatives(self, apps, [mpmath.mpf(1)] * len(apps), dof)
                name, scale = f"x_{klab}", mpmath.mpf(1)
            else:
                b = beta if isinstance(beta, (mpmath.mpf, mpmath.mpc)) else _mpc(as_rational(beta, "beta"))
                scales = [b if i == designed else mpmath.mpf(1) for i in range(len(apps))]
                _, grads, dscale, _ = _coupled_derivatives(self, apps, scales, dof)
                if dscale[designed] == 0:
                    raise NotSupportedError(f"beta = {mpmath.nstr(b, 10)} is a multiple root: it has no "
                                            "derivative with respect to the data")
                q, name, scale = b, "beta", -1 / dscale[designed]
            absolute, counts = self._modal_bound(grads, scale)
            rel = absolute / abs(q) if q != 0 else None
            without = None
            if self.model.residual != "none" and self.residual:
                if beta is not None:
                    without = self._beta_without_residual(apps, designed, dof, q, dps)
                else:  # Method 2: the coupled x_k of the same appendants without the residual
                    from ...methods.appendant import couple

                    without = _mpc(couple(self.without_residual(), apps).x[self.structure.dof_index(dof)])
            return ModalSensitivity(name, q, absolute, rel, counts["entries"],
                                    {k: g * scale for k, g in grads.items()}, counts, without,
                                    self.truncation(), self._last_gradient)

    def _modal_bound(self, grads, scale):
        m = self.model
        w = self.w
        wf = _mpc(w)
        fac = [_mpc(d) for d in _Entries(m, w, False).factors()]
        n_modes = m.n_modes
        g_lam = [mpmath.mpf(0)] * n_modes
        g_zeta = [mpmath.mpf(0)] * n_modes
        g_phi = {}
        g_res = mpmath.mpf(0)
        for (il, jl), g in grads.items():
            g = g * scale
            i, j = m._index[il], m._index[jl]
            pi, pj = m.phi(i), m.phi(j)
            for r in range(n_modes):
                a, b = _mpc(pi[r]), _mpc(pj[r])
                if a == 0 and b == 0:
                    continue
                d = fac[r]  # 1 / (m_r d_r)
                dd = d * d * (_mpc(m.modal_mass[r]) if m.modal_mass is not None else 1)  # 1 / (m_r d_r^2)
                if m.damped and m.damping[r]:
                    wr = m.natural_frequency(r)
                    g_lam[r] += g * (-a * b * dd) * (1 + 1j * _mpc(m.damping[r]) * wf / wr)
                    g_zeta[r] += g * (-2j * wr * wf * a * b * dd)
                else:
                    g_lam[r] += g * (-a * b * dd)
                g_phi[(i, r)] = g_phi.get((i, r), 0) + g * b * d
                g_phi[(j, r)] = g_phi.get((j, r), 0) + g * a * d
            if self.residual and m.residual != "none":
                g_res += abs(g) * abs(_mpc(m.residual_entry(i, j, w)))
        total = sum((abs(x) * abs(_mpc(m.eigenvalues[r])) for r, x in enumerate(g_lam)), mpmath.mpf(0))
        total += sum((abs(x) * abs(_mpc(m.phi(i)[r])) for (i, r), x in g_phi.items()), mpmath.mpf(0))
        if m.damped:
            total += sum((abs(x) * abs(_mpc(m.damping[r])) for r, x in enumerate(g_zeta)), mpmath.mpf(0))
        total += g_res
        counts = {"entries": len(grads), "eigenvalues": sum(1 for x in g_lam if x != 0),
                  "shape_entries": sum(1 for x in g_phi.values() if x != 0)}
        self._last_gradient = {"eigenvalues": g_lam, "shapes": g_phi, "damping": g_zeta if m.damped else None}
        return total, counts

    def _beta_without_residual(self, apps, designed, dof, beta, dps):
        from ...methods.design import design_appendant

        if len(apps) != 1:
            return None
        host = self.without_residual()
        a = design_appendant(host.structure, apps[0], dof, self.w, dps=min(dps, 30), receptance=host)
        real = [cr for cr in a.roots if cr.root.is_real]
        if not real:
            return None
        return min(real, key=lambda cr: abs(cr.root.value - beta)).root.value


@dataclass(frozen=True)
class ModalSensitivity(DataSensitivity):
    """:class:`~antires_sym.hosts.measured.DataSensitivity` over modal data, with the truncation and its effect.

    ``counts``: the receptance entries, eigenvalues and shape entries the
    quantity depends on; ``without_residual``: beta of the same design with
    the residual term left out (None without a residual); ``truncation``;
    ``modal_gradient``: the derivatives with respect to the modal data.
    """

    counts: dict = None
    without_residual: object = None
    truncation: Truncation = None
    modal_gradient: dict = None
    """dq/dlambda_r (``"eigenvalues"``, per mode), dq/dphi_ir (``"shapes"``, {(0-based DOF, mode): value}),
    dq/dzeta_r (``"damping"``, or None): mpmath numbers."""

    def residual_change(self):
        """Relative change of beta when the residual is left out, (beta_0 - beta) / beta; None without one."""
        if self.without_residual is None or self.value == 0:
            return None
        return (self.without_residual - self.value) / abs(self.value)

    def to_dict(self, digits=6):
        out = super().to_dict(digits)
        out.update(eigenvalues=self.counts["eigenvalues"], shape_entries=self.counts["shape_entries"])
        if self.without_residual is not None:
            out["without_residual"] = mpmath.nstr(self.without_residual, digits)
            out["residual_change"] = mpmath.nstr(self.residual_change(), 3)
        if self.truncation is not None:
            out["truncation"] = self.truncation.to_dict()
        return out

    def text(self):
        c = self.counts
        what = f"the modal data used ({c['eigenvalues']} eigenvalues, {c['shape_entries']} shape entries)"
        if self.relative is None:
            out = f"a relative error eps in {what} changes {self.quantity} (= 0) by up to " \
                  f"{mpmath.nstr(self.absolute, 3)} eps"
        else:
            out = f"a relative error eps in {what} moves {self.quantity} by up to {mpmath.nstr(self.relative, 3)} " \
                  "eps (relative, first order)"
        if self.without_residual is not None:
            out += (f"; without the residual term {self.quantity} = {mpmath.nstr(self.without_residual, 8)} "
                    f"({mpmath.nstr(100 * self.residual_change(), 3)} %)")
        return out


# -- search on a modal host ------------------------------------------------------------------

class _ModalBatchHost(_BatchHost):
    """The search's host of one batch on a modal model: R f, R[:, need] and the Gram matrix W.

    W plays the part of X^T M X in :class:`antires_sym.search.evaluate._BatchHost`:
    the search's dp/dw needs h^T M x = (1 / 2w) d/dw (e_k^T R f), and from
    (M1) (undamped) d R_ij / dw = 2 w sum_r phi_ir phi_jr / d_r^2 + 2 M_R^-1_ij / w^3,
    so W_ij = sum_r phi_ir phi_jr / d_r^2 + M_R^-1_ij / w^4 over X = [f, e_need...].
    """

    def __init__(self, view, w, need):
        load = {lab: view._load[lab] for lab in view._load}
        self.structure = view
        self.host = ModalReceptance(view.model.at(w), view.labels, load, needed=view._needed)
        self.host.structure = view
        self.w = self.host.w
        self.need = list(need)
        self.pos = {d: i + 1 for i, d in enumerate(self.need)}
        X = self.host.response().hstack(self.host.columns(self.need))
        self._X = X
        self.X = X.to_list()
        self._W = None
        self._balls = {}

    def _gram(self):
        m, v = self.structure.model, self.structure
        fac = m.modal_factors(self.w)
        sq = [d * d * (m.modal_mass[r] if m.modal_mass is not None else 1) for r, d in enumerate(fac)]
        # the modal load of each mode, phi_r^T f, and the shape rows of the needed DOF
        load = [(m._index[lab], val) for lab, val in v._load.items()]
        def vec(c):
            if c == 0:
                return [sum((m.phi(i)[r] * val for i, val in load), QQ(0)) for r in range(m.n_modes)]
            return list(m.phi(m._index[v.labels[c - 1]]))
        cols = [0] + self.need
        vecs = [vec(c) for c in cols]
        W = [[sum((a * b * s for a, b, s in zip(vecs[p], vecs[q], sq) if a and b), QQ(0))
              for q in range(len(cols))] for p in range(len(cols))]
        if m._MR is not None:
            w4 = self.w ** 4
            idx = [None if c == 0 else m._index[v.labels[c - 1]] for c in cols]
            for p in range(len(cols)):
                for q in range(len(cols)):
                    if idx[p] is not None and idx[q] is not None:
                        W[p][q] += m._MR.entry(idx[p], idx[q]) / w4
                    elif idx[p] is None and idx[q] is None:
                        W[p][q] += sum((m._MR.entry(i, j) * a * b for i, a in load for j, b in load), QQ(0)) / w4
                    else:
                        k = idx[q] if idx[p] is None else idx[p]
                        W[p][q] += sum((m._MR.entry(i, k) * a for i, a in load), QQ(0)) / w4
        return W
