"""Optional libraries, imported only where they are used.

``import antires_sym`` never imports Dask, pyuff, pyNastran or python-control;
the function that needs one calls :func:`require`, which imports it or raises
:class:`~antires_sym.errors.MissingDependencyError` naming the extra to install.

Examples
--------
>>> require("math", "none").pi > 3
True
>>> require("no_such_module_xyz", "dask")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
antires_sym.errors.MissingDependencyError: ... 'no_such_module_xyz': pip install "antires_sym[dask]"
"""

import importlib
import importlib.util

from .errors import MissingDependencyError

__all__ = ["require", "available"]


def require(module, extra):
    """Import ``module`` (dotted name) or raise MissingDependencyError naming ``extra``."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        if getattr(exc, "name", None) not in (None, module, top) and not str(getattr(exc, "name", "")).startswith(top):
            raise  # the library is there but one of *its* imports failed: not a missing extra
        raise MissingDependencyError(f"this needs the optional package {top!r}: "
                                     f"pip install \"antires_sym[{extra}]\"") from None


def available(module):
    """True when ``module`` can be imported (without importing it twice)."""
    return importlib.util.find_spec(module.split(".")[0]) is not None
