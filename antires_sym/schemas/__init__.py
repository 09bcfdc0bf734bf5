"""JSON Schemas (draft 2020-12) of the ``antires`` commands' ``--json`` output, schema ``antires/1``.

One file per command (``alpha.json``, ``beta.json``, ...) beside ``defs.json``, which defines what they
share: a real number ``{"value": float|null, "text": str[, "exact": "p/q"]}`` (the encoding of
:func:`antires_sym._numbers.number`), a complex one ``{"re", "im", "text"[, "exact"]}``, the ``units``
object, a certified root and the error object.  Every output is either the command's result (with
``"schema": "antires/1"`` and ``"units"``, and ``"error"`` added when the command failed after printing
its result) or an error object alone ``{"schema": "antires/1", "error": {...}}``.

>>> sorted(COMMANDS)[:3]
['alpha', 'attach', 'beta']
>>> schema("alpha")["$id"]
'https://antires-sym.invalid/schemas/1/alpha.json'
>>> validate("verify", {"schema": "antires/1", "error": {"type": "UsageError", "message": "m", "exit": 2}})
"""

import json
from importlib import resources

__all__ = ["COMMANDS", "BASE", "schema", "validator", "validate"]

#: The commands with a schema (one file each).
COMMANDS = ("alpha", "beta", "attach", "solve", "verify", "sweep", "search", "zeros", "model", "paper")
#: The base of the schemas' ``$id`` (an identifier, not a place to fetch them from).
BASE = "https://antires-sym.invalid/schemas/1/"


def _load(name):
    return json.loads(resources.files(__name__).joinpath(name).read_text(encoding="utf-8"))


def schema(command):
    """The JSON Schema of ``antires COMMAND --json`` (a dict)."""
    from ..errors import InvalidValueError

    if command not in COMMANDS:
        raise InvalidValueError(f"no schema for {command!r}: the commands are {', '.join(COMMANDS)}")
    return _load(f"{command}.json")


def validator(command):
    """A :mod:`jsonschema` validator of ``command``'s output, ``defs.json`` resolved locally.

    jsonschema (and referencing) come with the ``test`` extra."""
    from .._optional import require

    jsonschema = require("jsonschema", "test")
    from referencing import Registry, Resource

    names = ["defs.json"] + [f"{c}.json" for c in COMMANDS]
    registry = Registry().with_resources([(BASE + name, Resource.from_contents(_load(name))) for name in names])
    doc = schema(command)
    cls = jsonschema.validators.validator_for(doc)
    cls.check_schema(doc)
    return cls(doc, registry=registry)


def validate(command, obj):
    """Raise :class:`jsonschema.ValidationError` unless ``obj`` is a valid output of ``command``."""
    validator(command).validate(obj)
