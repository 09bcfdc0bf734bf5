"""The public API raises named errors.

Every public function is called with a working set of arguments, then with each argument replaced in
turn by a hostile value (wrong type, None, NaN, inf, a negative or huge size, text where a number is
meant, a complex number, a container): the call either works or raises an :class:`AntiresError`
(never an AttributeError, TypeError or a SymPy error from deep inside).  NumPy scalars of a valid
value (``np.int64(1)`` for a DOF or a size, ``np.float64(0.5)`` for a number) are accepted.
"""

import numpy as np
import pytest
from structures import chain

import antires_sym as ar
from antires_sym import multi, zeros
from antires_sym.errors import AntiresError, InputError, InvalidValueError, UnknownDOFError
from antires_sym.impedance import Receptance
from antires_sym.models import helicopter

S = chain([4, 1], [1, 1])
H = helicopter()
MOD = ar.Modification((1,))
AB = ar.absorber(2, 1, 1)
ROOT = ar.isolate([-2, 0, 1], 8)[0]

HOSTILE = {
    "None": None, "nan": float("nan"), "inf": float("inf"), "-inf": float("-inf"), "-1": -1, "0": 0,
    "huge": 10**12, "text": "abc", "list": [1, 2], "dict": {}, "object": object(), "np.nan": np.float64("nan"),
    "bool": True, "float": 0.5, "negative float": -0.5, "complex": 1j, "empty tuple": (), "np.bool": np.bool_(True),
    "np.array": np.array([1.0, 2.0]),
}

# (name, function, working arguments)
CASES = [
    ("as_rational", ar.as_rational, [0.5]),
    ("Modification(elements)", lambda e: ar.Modification(e), [(1,)]),
    ("Modification(property)", lambda p: ar.Modification((1,), p), ["stiffness"]),
    ("Modification.response", lambda s, w: MOD.response(s, w), [S, 1]),
    ("absorber", ar.absorber, [2, 1, 1]),
    ("point_mass", ar.point_mass, [2, 1]),
    ("beam", lambda *a: ar.beam(H, *a), [(29, 30), (37, 38), 4, "3e7", 1]),
    ("antiresonance", lambda s, m, d, w: ar.antiresonance(s, m, d, w, dps=8), [S, MOD, 1, 1]),
    ("antiresonance(dps)", lambda d: ar.antiresonance(S, MOD, 1, 1, dps=d), [8]),
    ("Receptance", ar.Receptance, [S, 1]),
    ("impedance", ar.impedance, [S, 1]),
    ("receptance_matrix", ar.receptance_matrix, [S, 1]),
    ("helicopter", lambda o: helicopter(o), [30]),
    ("isolate", lambda p: ar.isolate(p, 8), [[-2, 0, 1]]),
    ("isolate(dps)", lambda d: ar.isolate([-2, 0, 1], d), [8]),
    ("refine", ar.refine, [ROOT, 10]),
    ("compare", ar.compare, [ROOT, 0]),
    ("near", ar.near, [[-2, 0, 1], 1, "0.5"]),
    ("sensitivity", lambda s, m, w, d: ar.sensitivity(s, m, w, d, dps=8), [S, ar.Modification((2,)), 1, 1]),
    ("couple", ar.couple, [ar.Receptance(S, 1), [AB]]),
    ("design_appendant", lambda s, a, d, w: ar.design_appendant(s, a, d, w, dps=8), [S, ar.point_mass(2, 1), 1, 3]),
    ("design_appendant(dps)", lambda d: ar.design_appendant(S, ar.point_mass(2, 1), 1, 3, dps=d), [8]),
    ("Design", ar.Design, [AB]),
    ("boundary_impedance", ar.boundary_impedance, [AB, 3]),
    ("natural_frequencies", lambda s, d: ar.natural_frequencies(s, dps=d), [S, 8]),
    ("characteristic_polynomial", ar.characteristic_polynomial, [S]),
    ("assemble_coupled", ar.assemble_coupled, [S, [AB]]),
    ("combine", ar.combine, [[AB], 3]),
    ("reduction", ar.reduction, [[1, 2], [1, 1], (1,)]),
    ("multi.solve", lambda s, g, t, d: multi.solve(s, g, t, dps=d, omega=1), [S, [ar.Modification((2,))], [1], 8]),
    ("zeros.response", zeros.response, [S, 1]),
    ("zeros.natural_frequencies", zeros.natural_frequencies, [S, 8]),
    ("zeros.grounded", zeros.grounded, [S, 1]),
    ("zeros.determinant", zeros.determinant, [S]),
]


def _numpy_twin(value):
    """The same valid value as a NumPy scalar: np.int64 for an int, np.float64 for a float or decimal text."""
    if isinstance(value, int) and not isinstance(value, bool):
        return np.int64(value)
    if isinstance(value, (float, str)):
        try:
            return np.float64(float(value))
        except ValueError:
            return None
    return None


@pytest.mark.parametrize("name, f, args", CASES, ids=[c[0] for c in CASES])
def test_hostile_arguments_give_named_errors(name, f, args):
    f(*args)  # the working call
    for i in range(len(args)):
        for label, bad in HOSTILE.items():
            a = list(args)
            a[i] = bad
            try:
                f(*a)
            except AntiresError:
                pass
            except Exception as exc:  # noqa: BLE001 - the point of the test: no other exception escapes
                pytest.fail(f"{name}: argument {i} = {label} raised {type(exc).__name__}: {exc}")
        twin = _numpy_twin(args[i])
        if twin is not None:  # NumPy scalars of a valid value are accepted
            a = list(args)
            a[i] = twin
            f(*a)


def test_numpy_scalars_are_numbers():
    """NumPy 2's repr np.float64(0.5) was parsed as text and refused."""
    assert ar.as_rational(np.float64(0.5)) == ar.as_rational("0.5")
    assert ar.as_rational(np.float32(0.1)) == ar.as_rational("0.1")  # float32's shortest text, as typed
    assert ar.as_rational(np.int64(31)) == 31 and ar.as_rational(np.array(2.5)) == ar.as_rational("2.5")
    r = ar.antiresonance(H, ar.Modification((np.int64(12), np.int64(19))), np.int64(31), np.float64(60),
                        dps=np.int64(8))
    assert r.best().text == "-0.76025257" and r.dof == 31 and type(r.dof) is int
    assert ar.isolate([-2, 0, 1], np.int64(5))[1].text == "1.4142"


@pytest.mark.parametrize("call, error, words", [
    (lambda: ar.as_rational(np.float64("nan"), "EI"), InvalidValueError, "EI must be finite"),
    (lambda: ar.as_rational(np.bool_(True), "k"), InvalidValueError, "k must be a number"),
    (lambda: ar.as_rational(None, "w"), InvalidValueError, "w must be a number"),
    (lambda: ar.as_rational(1j, "w"), InvalidValueError, "w must be a real number"),
    (lambda: ar.antiresonance("model.toml", MOD, 1, 1), InputError, "structure must be a Structure"),
    (lambda: ar.antiresonance(S, (1,), 1, 1), InputError, "modification must be a Modification"),
    (lambda: ar.antiresonance(S, MOD, 2.5, 1), InputError, "dof must be a whole number"),
    (lambda: ar.antiresonance(S, MOD, 7, 1), UnknownDOFError, "DOF 7"),
    (lambda: ar.antiresonance(S, MOD, 1, 1, dps="30"), InputError, "dps must be a whole number"),
    (lambda: ar.Modification(12), InputError, "Modification elements must be a sequence"),
    (lambda: ar.Modification(()), InputError, "at least one element"),
    (lambda: ar.absorber(2.5, 1, 1), InputError, "boundary DOF must be a whole number"),
    (lambda: ar.beam(H, (29, 30), (37, 38), 10**12, 1, 1), InvalidValueError, "at most 2000"),
    (lambda: ar.isolate("x^2 - 2"), InputError, "a polynomial must be"),
    (lambda: ar.refine(1.4, 10), InputError, "refine takes a Root"),
    (lambda: ar.impedance(None, 1), InputError, "structure must be a Structure"),
    (lambda: multi.solve(None, [MOD], [1], omega=1), InputError, "model must be a Structure"),
    (lambda: zeros.response(S, None), InputError, "dof must be a whole number"),
])
def test_the_error_names_the_argument(call, error, words):
    with pytest.raises(error, match=words):
        call()


@pytest.mark.parametrize("call, words", [
    (lambda: _search(max_megabytes=-1), "max_megabytes must be a positive number, got -1"),
    (lambda: _search(max_megabytes=float("nan")), "max_megabytes must be a positive number, got nan"),
    (lambda: _sweep(max_megabytes=0), "max_megabytes must be a positive number, got 0"),
    (lambda: _sweep(batch_size=0), "the batch size must be an integer >= 1, got 0"),
    (lambda: _sweep(batch_size=2.5), "the batch size must be an integer >= 1, got 2.5"),
    (lambda: Receptance(S, 1, max_megabytes="lots"), "max_megabytes must be a positive number"),
])
def test_run_limits_are_checked_before_the_work(call, words):
    """search(max_megabytes=-1 or nan) and sweep(batch_size=0) ran (a small model never consults the limit; 0 was
    taken as the default batch size): each is refused at the call, naming the argument."""
    with pytest.raises(InputError, match=words):
        call()


def _search(**kw):
    from antires_sym.search import candidates, search

    return search(S, candidates(S, max_size=1), [1], [1], dps=5, **kw)


def _sweep(**kw):
    from antires_sym.sweep import sweep

    return sweep(S, [MOD], [1], [1, 2], dps=5, **kw)
