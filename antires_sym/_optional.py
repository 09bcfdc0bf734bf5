"""Optional libraries, imported only where they are used.

``import antires_sym`` never imports Dask, pyuff, pyNastran, python-control,
pandas or IPython; the function that needs one calls :func:`require`, which
imports it or raises :class:`~antires_sym.errors.MissingDependencyError`
naming the smallest extra that provides it and the exact pip command
(:data:`EXTRAS`, the table of ``pyproject.toml``'s extras).

Examples
--------
>>> require("math").pi > 3
True
>>> install_hint("pyuff")
'pip install "antires_sym[uff]"'
>>> require("no_such_module_xyz", "dask")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
antires_sym.errors.MissingDependencyError: ... 'no_such_module_xyz', ...: pip install "antires_sym[dask]"
"""

import importlib
import importlib.util

from .errors import MissingDependencyError

__all__ = ["require", "available", "install_hint", "EXTRAS"]

#: Top-level module -> the smallest extra of ``pyproject.toml`` that installs it.
EXTRAS = {
    "pyuff": "uff",
    "pyNastran": "nastran",
    "cpylog": "nastran",
    "docopt": "nastran",
    "colorama": "nastran",
    "dask": "dask",
    "distributed": "dask",
    "control": "control",
    "slycot": "control",
    "pandas": "frames",
    "IPython": "notebooks",
    "ipywidgets": "notebooks",
    "jupyterlab": "notebooks",
    "numba": "fast",
}

# pyNastran 1.4.1 (its newest release) declares numpy<2, so the nastran extra holds its requirements
# and pyNastran itself is installed without them (pyproject.toml says why)
_NASTRAN_STEP = 'pip install --no-deps "pyNastran>=1.4"'


def install_hint(module, extra=None):
    """The exact pip command that makes ``module`` importable.

    The extra is looked up in :data:`EXTRAS` by the top-level name; ``extra``
    is used for a module the table does not know.

    >>> install_hint("pyNastran.op4.op4")
    'pip install "antires_sym[nastran]" && pip install --no-deps "pyNastran>=1.4"'
    >>> install_hint("distributed")
    'pip install "antires_sym[dask]"'
    """
    top = module.split(".")[0]
    extra = EXTRAS.get(top, extra)
    if extra is None:
        return f"pip install {top}"
    command = f'pip install "antires_sym[{extra}]"'
    return f"{command} && {_NASTRAN_STEP}" if top == "pyNastran" else command


def require(module, extra=None):
    """Import ``module`` (dotted name) or raise MissingDependencyError naming the extra that provides it.

    ``extra`` is a fallback for a module :data:`EXTRAS` does not list (the
    table wins, so a caller's older extra name, such as ``formats``, still
    gets the smallest one).
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        name = str(getattr(exc, "name", None) or "")
        if name and name != module and not name.startswith(top):
            # the library is there but one of *its* imports failed: name that one
            missing = name.split(".")[0]
            if missing not in EXTRAS:
                raise
            raise MissingDependencyError(f"{top!r} needs the optional package {missing!r}, which is not "
                                         f"installed: {install_hint(missing)}") from None
        raise MissingDependencyError(f"this needs the optional package {top!r}, which is not installed: "
                                     f"{install_hint(module, extra)}") from None


def available(module):
    """True when ``module`` can be imported (without importing it twice)."""
    return importlib.util.find_spec(module.split(".")[0]) is not None
