"""antires_sym: exact design of antiresonances by structural modification.

The method of "Structural Modification to Achieve Antiresonance in
Helicopters" (J. Aircraft): a design parameter (alpha, beta) that makes a chosen
DOF antiresonant is a root of an exact polynomial g_k.  Models are assembled
over the rationals, the polynomials come from Faddeev-LeVerrier exactly, and
roots are certified with Arb (python-flint).
"""

from . import fe
from .engines.leverrier import faddeev_leverrier, resolvent
from .errors import (
    AntiresError,
    InputError,
    InvalidValueError,
    NoSolutionError,
    NotSupportedError,
    PrecisionError,
    ResonanceError,
    UnknownDOFError,
    UnknownElementError,
    WorkLimitError,
)
from .impedance import Receptance, impedance, receptance_matrix
from .methods.appendant import (
    Appendant,
    CoupledResponse,
    absorber,
    assemble_coupled,
    beam,
    boundary_impedance,
    characteristic_polynomial,
    combine,
    couple,
    natural_frequencies,
    point_mass,
    spring,
)
from .methods.design import Design, Reduction, design_appendant, reduction
from .methods.design import beta as BETA  # noqa: N812 - the Symbol under its capital name (see below)
from .methods.modification import Antiresonance, FloatResponse, Modification, antiresonance
from .methods.modification import alpha as ALPHA  # noqa: N812 - the Symbol (see below)
from .model import Element, Structure
from .models import helicopter
from .rational import as_rational
from .response import ClassifiedRoot, DofResponse, RationalResponse
from .roots import Root, compare, isolate, near, refine
from .sensitivity import Derivative, RootSensitivity, sensitivity
from .units import Units

# The paper's parameters are SymPy Symbols under capital names; the lower-case public names are the design
# functions, as the commands ``antires alpha`` and ``antires beta`` are (a public callable never is a Symbol).
alpha = antiresonance
"""Method 1's design, :func:`antiresonance` (the Python side of ``antires alpha``); the Symbol is :data:`ALPHA`."""
beta = design_appendant
"""Method 3's design, :func:`design_appendant` (the Python side of ``antires beta``); the Symbol is :data:`BETA`."""

__version__ = "0.1.0"


# Where the modules of the flat layout of rounds 1 and 2 now live: ``from antires_sym import numeric`` still
# works (``import antires_sym.numeric`` does not; the new path is the one to write).
_MOVED = {"leverrier": "engines", "banded": "engines", "multimodular": "engines", "pencil": "engines",
          "numeric": "engines", "sparse": "engines", "modification": "methods", "appendant": "methods",
          "design": "methods", "damped": "methods", "measured": "hosts", "modal": "hosts"}


def __getattr__(name):
    import importlib

    # the file readers (TOML, .npz, Matrix Market, Nastran, Abaqus, UFF) load on first use: most commands and
    # sessions never read a file, and they are a tenth of the package's import time
    if name in ("io", "load_structure"):
        io = importlib.import_module(".io", __name__)  # sets the attribute: no second call
        return io if name == "io" else io.load_structure
    if name in _MOVED:
        return importlib.import_module(f".{_MOVED[name]}.{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "AntiresError",
    "Antiresonance",
    "Appendant",
    "CoupledResponse",
    "Design",
    "Reduction",
    "absorber",
    "assemble_coupled",
    "beam",
    "beta",
    "boundary_impedance",
    "characteristic_polynomial",
    "combine",
    "couple",
    "design_appendant",
    "natural_frequencies",
    "point_mass",
    "spring",
    "reduction",
    "ALPHA",
    "BETA",
    "Units",
    "ClassifiedRoot",
    "DofResponse",
    "Element",
    "FloatResponse",
    "InputError",
    "InvalidValueError",
    "Modification",
    "NoSolutionError",
    "NotSupportedError",
    "PrecisionError",
    "RationalResponse",
    "Receptance",
    "ResonanceError",
    "Root",
    "RootSensitivity",
    "Derivative",
    "Structure",
    "UnknownDOFError",
    "UnknownElementError",
    "WorkLimitError",
    "load_structure",
    "alpha",
    "antiresonance",
    "as_rational",
    "faddeev_leverrier",
    "fe",
    "helicopter",
    "impedance",
    "isolate",
    "compare",
    "near",
    "refine",
    "sensitivity",
    "receptance_matrix",
    "resolvent",
    "__version__",
]
