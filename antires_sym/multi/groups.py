"""Parameter groups: one design parameter each, Method 1 (alpha) or Method 3 (beta).

A *group* is what one parameter changes.  A Method 1 group is a
:class:`~antires_sym.methods.modification.Modification` -- the stiffness (EI) or the
mass density of some elements scaled by (1 + alpha_i), an impedance change
alpha_i D_i on the DOF the elements touch (paper Eq. 8; D_i = -w^2 M_e for mass,
so it depends on w).  A Method 3 group is a
:class:`~antires_sym.methods.design.Design` or an
:class:`~antires_sym.methods.appendant.Appendant` -- an attached structure scaled by
beta_i, an impedance change beta_i H_BB,i(w) on its boundary DOF (Eqs. 33, 37).
Mixed groups are allowed; parameter i is named ``alpha<i>`` or ``beta<i>`` by
its position (1-based).

What the engine needs from the host for each kind: a Method 3 group needs only
the host's DOF numbers and receptances (the appendant's own M_A, K_A give
H_BB); a Method 1 group needs the host's element table
(``host.structure.modification_matrix``), i.e. a model.
"""

from dataclasses import dataclass

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from ..errors import InputError, NotSupportedError, UnknownDOFError
from ..methods.appendant import Appendant, boundary_impedance
from ..methods.design import Design
from ..methods.modification import Modification, _rank_factor

__all__ = ["Group", "as_groups", "impedance_changes"]


@dataclass(frozen=True)
class Group:
    """One parameter group: the change it scales, its name and its realizable range.

    Attributes
    ----------
    change : Modification or Appendant
        What the parameter scales.
    name : str
        ``alpha<i>`` (Method 1) or ``beta<i>`` (Method 3), i = position, 1-based.
    kind : str
        ``"alpha"`` or ``"beta"``.
    lower : QQ
        Realizable values are > lower: -1 for alpha (the property stays
        positive), 0 for beta (the appendant exists).

    Examples
    --------
    >>> from antires_sym.methods.modification import Modification
    >>> from antires_sym.methods.appendant import point_mass
    >>> [(g.name, g.lower) for g in as_groups([Modification((12, 19)), point_mass(33, 1)])]
    [('alpha1', -1), ('beta2', 0)]
    """

    change: object
    name: str
    kind: str
    lower: object

    @property
    def is_appendant(self):
        return self.kind == "beta"

    def describe(self):
        """What the parameter scales, in words."""
        c = self.change
        if self.kind == "alpha":
            els = ", ".join(str(e) for e in c.elements)
            return f"{c.property} of element{'s' if len(c.elements) > 1 else ''} {els} scaled by (1 + {self.name})"
        return f"{c.name} scaled by {self.name} ({self.name} M_A, {self.name} K_A)"

    def to_dict(self):
        """JSON-ready: name, kind and what it scales."""
        c = self.change
        out = {"name": self.name, "kind": self.kind, "scales": self.describe()}
        if self.kind == "alpha":
            out.update(elements=list(c.elements), property=c.property)
        else:
            out.update(appendant=c.name, boundary=list(c.host_dofs))
        return out

    def spillover_group(self):
        """The object :mod:`antires_sym.spillover` takes for this group."""
        return self.change

    def designed_values(self, structure, value, dps=30):
        """The designed property values at ``value`` (a number: rational or mpmath).

        Method 1: ``[(element, name, base, base (1 + alpha))]``; Method 3:
        ``[(appendant, name, base, beta base)]`` for the values that scale.
        """
        if self.kind == "alpha":
            return self.change.designed_values(structure, value, dps)
        return [(self.change.name, n, b, v) for n, b, v in Design(self.change).designed_values(value, dps)]


def as_groups(changes):
    """The :class:`Group` of each change (Modification, Design, Appendant or Group), named by position.

    Raises
    ------
    InputError
        Not a change; a Design with fixed appendants (couple them into the
        host instead); no group at all.
    """
    from .. import _args

    out = []
    if isinstance(changes, (Group, Design, Appendant, Modification)):
        changes = (changes,)
    for i, c in enumerate(_args.sequence(changes, "groups", "a sequence of parameter groups"), start=1):
        if isinstance(c, Group):
            c = c.change
        if isinstance(c, Design):
            if c.fixed:
                raise NotSupportedError(f"parameter group {i}: a Design with fixed appendants; give the "
                                        "appendant itself (each group is one parameter)")
            c = c.appendant
        if isinstance(c, Modification):
            out.append(Group(c, f"alpha{i}", "alpha", QQ(-1)))
        elif isinstance(c, Appendant):
            out.append(Group(c, f"beta{i}", "beta", QQ(0)))
        else:
            raise InputError(f"parameter group {i} must be a Modification (Method 1) or an Appendant / Design "
                             f"(Method 3), got {type(c).__name__}")
    if not out:
        raise InputError("no parameter group given")
    return tuple(out)


def impedance_changes(groups, host):
    """Per group: (touched host DOF, D_i(w) on them, its rank factors C_i, F_i), checked.

    ``host`` follows the receptance protocol (``host.w``, ``host.structure``);
    Method 1 groups read the host's element table.

    Raises
    ------
    InputError
        A group that changes nothing at w (D_i = 0), or groups whose changes
        are linearly dependent (two identical groups, ...): their parameters
        are not independent.
    UnknownDOFError
        An appendant attached to a DOF the host does not have.
    """
    s, w = host.structure, host.w
    out = []
    for g in groups:
        if g.kind == "alpha":
            if getattr(s, "elements", None) is None or not hasattr(s, "modification_matrix"):
                raise NotSupportedError(f"{g.name} ({g.describe()}) needs the host's element table: a host known "
                                        "only by measured receptances takes appendant groups only")
            m, D = g.change.matrix(s, w)
        else:
            a = g.change
            if a.damped:
                raise NotSupportedError(f"{g.name}: {a.name} is damped; the several-parameter engine is undamped")
            for h in a.host_dofs:
                try:
                    s.dof_index(h)
                except UnknownDOFError:
                    raise UnknownDOFError(f"{g.name}: {a.name} is attached to DOF {h!r}, which is not a DOF of "
                                          f"{s.name} (DOF are 1..{s.N})") from None
            order = sorted(range(len(a.host_dofs)), key=lambda i: a.host_dofs[i])
            H = boundary_impedance(a, w)
            m = tuple(a.host_dofs[i] for i in order)
            D = H.extract(order, order)
        if D.is_zero_matrix:
            raise InputError(f"parameter group {g.name} ({g.describe()}) changes nothing at w = {w} rad/s: "
                             "its impedance change is zero")
        F, pivots = _rank_factor(D)
        C = D.extract(list(range(len(m))), list(pivots))
        out.append((tuple(m), D, C, F))
    _check_independent(groups, out, w)
    return out


def _check_independent(groups, changes, w):
    """The impedance changes D_1..D_p must be linearly independent (as matrices on the union of DOF)."""
    dofs = sorted({d for m, _, _, _ in changes for d in m})
    pos = {d: i for i, d in enumerate(dofs)}
    n = len(dofs)
    rows = []
    for m, D, _, _ in changes:
        v = [QQ(0)] * (n * n)
        Dl = D.to_list()
        for a, da in enumerate(m):
            for b, db in enumerate(m):
                v[pos[da] * n + pos[db]] = Dl[a][b]
        rows.append(v)
    for i in range(len(rows)):
        for j in range(i + 1, len(rows)):
            pair = DomainMatrix([rows[i], rows[j]], (2, n * n), QQ)
            if pair.rank() < 2:
                raise InputError(
                    f"parameter groups {groups[i].name} and {groups[j].name} change the impedance in proportion "
                    f"at w = {w} rad/s ({groups[i].describe()}; {groups[j].describe()}): they are one parameter, "
                    "not two; drop one")
    if len(rows) > 2 and DomainMatrix(rows, (len(rows), n * n), QQ).rank() < len(rows):
        names = ", ".join(g.name for g in groups)
        raise InputError(f"the impedance changes of the parameter groups {names} are linearly dependent at "
                         f"w = {w} rad/s: fewer independent parameters than groups")
