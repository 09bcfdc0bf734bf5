"""How a result shows itself: one small protocol shared by every public result type.

Every result (responses, roots, spectra, designs, solve, search and sweep results, structures,
reports) follows the habits of SymPy, pandas and python-control:

- ``repr(x)``: one short line, ``<TypeName what it is>``; never a matrix, never a 150-digit rational;
- ``x._repr_html_()``: a compact table for Jupyter, decimals at :data:`DIGITS` significant digits,
  the exact value one attribute away (``x.exact``, ``x.g``, ``x.values[i].exact``);
- ``x._repr_latex_()`` where a formula is the point (responses);
- ``x.to_dict()``: JSON-ready, every real number encoded by :func:`antires_sym._numbers.number`,
  ``json.dumps(x.to_dict(), allow_nan=False)`` works; a ``units`` object where the result has units;
- ``x.to_frame()``: a :class:`pandas.DataFrame` of the table (pandas imported on first use; without
  it, :class:`~antires_sym.errors.MissingDependencyError` names the ``frames`` extra);
- ``x.plot(ax=None)`` where a picture is what people want (returns the Axes).

Figures made by :mod:`antires_sym.plots` are instances of :func:`figure_class`: a matplotlib
``Figure`` that also has ``_repr_png_``, so Jupyter shows it with no ``%matplotlib`` magic and no
pyplot call, and outside Jupyter nothing changes (no pyplot state, no GUI window).  ipykernel
registers its inline PNG formatter for ``Figure`` only when pyplot is imported with the inline
backend, which is why a bare ``Figure`` used to print as ``<Figure size 650x550 with 1 Axes>``.

>>> from fractions import Fraction
>>> html_table([{"alpha": Fraction(-3, 5), "class": "antiresonance"}])[:7]
'<table '
>>> cell(Fraction(1, 3)), cell(None), cell(True)
('0.333333', '', 'yes')
"""

import html
import math

from sympy import Poly as _SymPyPoly

from ._numbers import decimal_text, number

__all__ = ["Result", "Poly", "shown", "DIGITS", "cell", "html_table", "frame", "jsonable", "short", "figure_class",
           "new_figure", "PROPERTY_QUANTITY", "property_unit"]

DIGITS = 6
"""Significant digits of the decimals in reprs and HTML tables (the exact value stays the attribute)."""

MAX_REPR = 200
"""The longest ``repr`` of a result."""

PROPERTY_QUANTITY = {
    "EI": "EI", "EI1": "EI", "EI2": "EI", "k": "stiffness", "m0": "mass_per_length",
    "m1": "mass_per_length", "m": "mass", "L": "length", "c": "damping", "J": "inertia",
    "kt": "rotational_stiffness", "alpha": None, "beta": None,
}
"""The quantity of an element or appendant property (``None``: dimensionless)."""


def property_unit(units, name):
    """The unit name of the property ``name`` (``"EI1"``, ``"k"``, ...) under ``units``; ``""`` if none."""
    q = PROPERTY_QUANTITY.get(str(name))
    if q is None or units is None:
        return ""
    return units.name(q)


def short(text, n=MAX_REPR):
    """``text`` cut to ``n`` characters (an ellipsis marks the cut)."""
    text = " ".join(str(text).split())
    if len(text) <= n:
        return text
    tail = ">" if text.endswith(">") else ""
    return text[: n - 4 - len(tail)] + " ..." + tail


def _is_number(v):
    if isinstance(v, bool):
        return False
    if isinstance(v, (int, float)):
        return True
    return hasattr(v, "man_exp") or (hasattr(v, "numerator") and hasattr(v, "denominator")) \
        or type(v).__name__ in ("PythonMPQ", "mpq", "fmpq", "fmpz", "Rational", "Integer")


def cell(v, digits=DIGITS):
    """A value as table text: numbers to ``digits`` significant digits, booleans yes/no, None empty."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    text = getattr(v, "text", None)
    if isinstance(text, str) and _is_number(v):
        return text
    if _is_number(v):
        try:
            return decimal_text(v, digits)
        except TypeError:
            return str(v)
    if isinstance(v, complex):
        return f"{decimal_text(v.real, digits)}{'+' if v.imag >= 0 else '-'}{decimal_text(abs(v.imag), digits)}i"
    if isinstance(v, (tuple, list)):
        return ", ".join(cell(x, digits) for x in v)
    return str(v)


def html_table(rows, caption=None, columns=None, digits=DIGITS):
    """An HTML table of ``rows`` (dicts column -> value), values through :func:`cell`."""
    rows = list(rows)
    if columns is None:
        columns = []
        for r in rows:
            columns += [c for c in r if c not in columns]
    cap = f"<caption style='text-align:left'>{html.escape(caption)}</caption>" if caption else ""
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(cell(r.get(c), digits))}</td>" for c in columns) + "</tr>"
                   for r in rows)
    if not rows:
        body = f"<tr><td colspan='{max(len(columns), 1)}'><i>none</i></td></tr>"
    return f"<table class='antires'>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _frame_value(v):
    if v is None or isinstance(v, (bool, str, int, float)):
        return v
    if _is_number(v):
        try:
            return float(v)
        except (TypeError, ValueError, OverflowError):
            return str(v)
    if isinstance(v, (tuple, list)):
        return ", ".join(cell(x) for x in v)
    return str(v)


def frame(rows, columns=None):
    """A pandas DataFrame of ``rows`` (numbers as floats: the exact values stay on the result)."""
    from ._optional import require

    pd = require("pandas", "frames")
    rows = [{k: _frame_value(v) for k, v in r.items()} for r in rows]
    return pd.DataFrame(rows, columns=columns)


def jsonable(v, dps=15):
    """``v`` made JSON-ready: numbers as :func:`~antires_sym._numbers.number`, tuples as lists,
    results and units by their ``to_dict()``, anything else by ``str``."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, int):
        return v
    if isinstance(v, float):
        return number(v, dps=dps) if math.isfinite(v) else {"value": None, "text": str(v)}
    if _is_number(v):
        try:
            return number(v, dps=dps)
        except TypeError:
            return str(v)
    if isinstance(v, dict):
        return {str(k): jsonable(x, dps) for k, x in v.items()}
    if isinstance(v, (tuple, list)):
        return [jsonable(x, dps) for x in v]
    to_dict = getattr(v, "to_dict", None)
    if callable(to_dict) and not isinstance(v, type):
        return to_dict()
    return str(v)


class Result:
    """The protocol's shared part.  A result class defines :meth:`_summary` (the words of its
    ``repr``), :meth:`_rows` (its table) and ``to_dict``; the rest comes from here.

    ``_repr_html_`` is the table of :meth:`_rows` captioned by :meth:`_summary`; ``to_frame`` the same
    rows as a DataFrame.  Dataclasses using it are declared with ``repr=False``.
    """

    __slots__ = ()

    def _summary(self):
        return ""

    def _rows(self):
        return [self._row()] if hasattr(self, "_row") else []

    def _columns(self):
        return None

    def __repr__(self):
        s = self._summary()
        return short(f"<{type(self).__name__}{' ' + s if s else ''}>")

    def _repr_pretty_(self, p, cycle):
        p.text(repr(self))

    def _repr_html_(self):
        return html_table(self._rows(), caption=self._caption(), columns=self._columns())

    def _caption(self):
        return f"{type(self).__name__}: {self._summary()}" if self._summary() else type(self).__name__

    def to_frame(self):
        """The table of this result as a :class:`pandas.DataFrame` (pandas: the ``frames`` extra)."""
        return frame(self._rows(), self._columns())

    def to_dict(self):
        return jsonable({"type": type(self).__name__, "rows": self._rows()})


# -- figures that show themselves -------------------------------------------------------------

_FIGURE = []


def _png(fig):
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    buf = io.BytesIO()
    FigureCanvasAgg(fig)  # a Figure not made through pyplot has no canvas that can print
    fig.savefig(buf, format="png", dpi=getattr(fig, "_display_dpi", 90), bbox_inches="tight")
    return buf.getvalue()


def figure_class():
    """The Figure class of :mod:`antires_sym.plots` (matplotlib imported on the first call).

    A :class:`matplotlib.figure.Figure` with ``_repr_png_``, and whose Axes (made by
    ``add_subplot``/``subplots``) have ``_repr_png_`` too, so that a cell ending in a returned Axes
    or Figure shows the picture in Jupyter with no magic.  Nothing else differs from ``Figure``.
    """
    if _FIGURE:
        return _FIGURE[0]
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    class ShownAxes(Axes):
        """An Axes whose Jupyter display is its figure's picture."""

        def _repr_png_(self):
            return self.figure._repr_png_()

    class ShownFigure(Figure):
        """A matplotlib Figure that displays itself as PNG in Jupyter (no pyplot, no magic)."""

        def add_subplot(self, *args, **kwargs):
            if "projection" not in kwargs and "polar" not in kwargs:
                kwargs.setdefault("axes_class", ShownAxes)
            return super().add_subplot(*args, **kwargs)

        def _repr_png_(self):
            return _png(self)

    ShownAxes.__module__ = ShownFigure.__module__ = __name__
    ShownAxes.__qualname__, ShownFigure.__qualname__ = "ShownAxes", "ShownFigure"
    _FIGURE.append(ShownFigure)
    return ShownFigure


def new_figure(**kwargs):
    """A new :func:`figure_class` Figure (keyword arguments as :class:`matplotlib.figure.Figure`)."""
    return figure_class()(**kwargs)


def new_axes(ax=None, figsize=(8.0, 4.5), **kwargs):
    """``ax``, or one Axes on a new self-showing Figure of ``figsize`` (constrained layout)."""
    if ax is not None:
        return ax
    kwargs.setdefault("layout", "constrained")
    return new_figure(figsize=figsize, **kwargs).add_subplot()


def coefficients(poly, order="ascending"):
    """The exact coefficients of a univariate SymPy ``Poly`` as Fractions, in the named ``order``.

    ``"ascending"`` (constant first) is this package's order (``FloatResponse``, ``to_float``,
    NumPy's ``polynomial`` module); ``"descending"`` (leading first) is SymPy's ``all_coeffs()``,
    python-control's and SciPy's (``numpy.polyval``).

    >>> from sympy import Poly, symbols, QQ
    >>> p = Poly([QQ(1), QQ(0), QQ(-3, 5)], symbols("x"), domain=QQ)   # x**2 - 3/5
    >>> coefficients(p), coefficients(p, "descending")
    ((Fraction(-3, 5), Fraction(0, 1), Fraction(1, 1)), (Fraction(1, 1), Fraction(0, 1), Fraction(-3, 5)))
    """
    from fractions import Fraction

    from .errors import InvalidValueError

    if order not in ("ascending", "descending"):
        raise InvalidValueError(f"order {order!r}: expected 'ascending' or 'descending'")
    desc = tuple(Fraction(int(c.numerator), int(c.denominator)) for c in poly.rep.to_list()) or (Fraction(0),)
    return desc if order == "descending" else desc[::-1]


def latex_symbol(v):
    """The LaTeX of a SymPy symbol (``\\lambda``, ``s``, ``\\alpha``)."""
    from sympy import latex

    return latex(v)


class Poly(_SymPyPoly):
    r"""A SymPy ``Poly`` whose Jupyter LaTeX is readable: factored over QQ (exactly), coefficients
    written to :data:`DIGITS` significant digits, instead of 150-digit fractions.

    It *is* the exact Poly (same class name, ``==``, hash and arithmetic as SymPy's; results of
    arithmetic stay this class); only ``_repr_latex_`` differs.  ``sympy.latex(p)`` still gives
    SymPy's exact LaTeX.  (With ``sympy.init_printing()`` IPython's SymPy formatter takes over.)

    >>> from sympy import QQ, symbols
    >>> p = shown(_SymPyPoly([QQ(1), QQ(-1, 3 * 10**40)], symbols("alpha"), domain=QQ))
    >>> print(p._repr_latex_())
    $\displaystyle \left(\alpha - 3.33333 \cdot 10^{-41}\right)$
    >>> p == _SymPyPoly(p.as_expr(), p.gen, domain=QQ), type(p * p).__name__
    (True, 'Poly')
    """

    __slots__ = ()

    def _repr_latex_(self):
        from .response import _poly_latex

        if len(self.gens) != 1:
            return _SymPyPoly._repr_latex_(self)
        return f"$\\displaystyle {_poly_latex(self, self.gen, DIGITS)}$"


def shown(p):
    """``p`` (a SymPy Poly) as a :class:`Poly` that displays readably; other values unchanged."""
    if type(p) is _SymPyPoly:
        return Poly.new(p.rep, *p.gens)
    return p
