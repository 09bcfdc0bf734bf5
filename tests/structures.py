"""Small hand-made structures for the tests (importable: the tests folder is on sys.path)."""

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym import fe
from antires_sym.model import Element, Structure
from antires_sym.rational import as_rational


def chain(ks, ms, load=None, name="spring-mass chain"):
    """Masses ms[i] on DOF i+1, spring ks[0] to ground, ks[i] between DOF i and i+1.

    Element i + 1 is spring ks[i]; element 100 + i is point mass ms[i].
    """
    n = len(ms)
    elements, K_parts, M_parts = [], [], []
    for i, k in enumerate(ks):
        kq = as_rational(k)
        if i == 0:
            Ke = DomainMatrix([[kq]], (1, 1), QQ)
            dofs = (1,)
        else:
            Ke = fe.spring(kq)
            dofs = (i, i + 1)
        zero = DomainMatrix.zeros(Ke.shape, QQ)
        elements.append(Element(i + 1, dofs, Ke, zero, (("k", kq),), "spring"))
        K_parts.append(([d - 1 for d in dofs], Ke))
    for i, m in enumerate(ms):
        Me = DomainMatrix([[as_rational(m)]], (1, 1), QQ)
        zero = DomainMatrix.zeros((1, 1), QQ)
        elements.append(Element(100 + i, (i + 1,), zero, Me, (("m", as_rational(m)),), "mass"))
        M_parts.append(([i], Me))
    f = load if load is not None else [1] + [0] * (n - 1)
    return Structure(M=fe.assemble(n, M_parts), K=fe.assemble(n, K_parts),
                     f=fe.assemble_vector(n, [(list(range(n)), [as_rational(v) for v in f])]),
                     elements=tuple(elements), name=name)
