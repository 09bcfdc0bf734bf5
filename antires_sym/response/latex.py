"""LaTeX text of the exact polynomials of a response: decimal coefficients, factored forms.
"""

import mpmath
from sympy import latex

from ..roots import to_flint


def _decimal_latex(q, digits):
    """A rational as LaTeX decimal text, e.g. 1.92367 \\cdot 10^{-52}."""
    if q == 1:
        return "1"
    t = mpmath.nstr(mpmath.mpf(int(q.p)) / int(q.q), digits, min_fixed=-4, max_fixed=6)
    if "e" in t:
        m, e = t.split("e")
        t = f"{m} \\cdot 10^{{{int(e)}}}"
    return t


def _factors_latex(p, param, digits=6):
    """(leading coefficient, [LaTeX of each monic irreducible factor, powers included]).

    The factorization is exact (over QQ, python-flint); only the printed
    coefficients are rounded to ``digits`` significant digits.
    """
    f = to_flint(p)
    lc, factors = f.leading_coefficient(), f.factor()[1]  # factor()[0] is the content, not lc
    a = latex(param)
    out = []
    for q, e in factors:
        q = q / q.leading_coefficient()
        terms = []
        for i, c in reversed(list(enumerate(q.coeffs()))):
            if c == 0:
                continue
            mono = "" if i == 0 else a if i == 1 else f"{a}^{{{i}}}"
            mag = _decimal_latex(abs(c), digits)
            body = mono if (mag == "1" and mono) else f"{mag}\\,{mono}" if mono else mag
            terms.append(("-" if c < 0 else "+", body))
        text = " ".join(f"{sg} {b}" for sg, b in terms).lstrip("+ ")
        if text.startswith("- "):
            text = "-" + text[2:]
        text = f"\\left({text}\\right)" if len(terms) > 1 or e > 1 else text
        out.append(text + (f"^{{{e}}}" if e > 1 else ""))
    return lc, out


def _poly_latex(p, param, digits=6, extra=""):
    """p factored over QQ, coefficients shown to ``digits`` digits; ``extra`` appended (a grey factor)."""
    if p.is_zero:
        return "0"
    lc, fs = _factors_latex(p, param, digits)
    c = _decimal_latex(lc, digits)
    body = "\\,".join(fs) + extra
    if not body:
        return c
    return body if c == "1" else f"-{body}" if c == "-1" else f"{c}\\,{body}"
