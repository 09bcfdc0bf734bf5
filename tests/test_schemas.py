"""Every command's --json output validates against its JSON Schema (antires_sym/schemas), error objects too."""

import json

import jsonschema
import pytest

from antires_sym.cli import main
from antires_sym.schemas import COMMANDS, schema, validate, validator

EXAMPLE = "examples/cantilever.toml"

# one quick run of every command (and of its variants with another JSON shape)
RUNS = [
    ("alpha", ["--elements", "12", "19", "--dof", "31", "--dps", "10"], 0),
    ("alpha", ["--elements", "12", "19", "--dof", "21", "--damping", "--dps", "8"], 0),
    ("alpha", ["--elements", "12", "19", "--dof", "23"], 1),  # no realizable root: the result and the error
    ("alpha", ["--model", EXAMPLE, "--elements", "2-3", "--dof", "7", "--dps", "8"], 0),
    ("beta", ["--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33", "--dps", "8"], 0),
    ("beta", ["--model", EXAMPLE, "--absorber", "3:2e4:10", "--dof", "7", "--omega", "30", "--dps", "8"], 0),
    ("attach", ["--absorber", "33:3600:1", "--dofs", "31,33", "--frequencies", "--dps", "8"], 0),
    ("solve", ["--elements", "12", "--elements", "19", "--dof", "31", "--dof", "27", "--dps", "8"], 0),
    ("solve", ["--elements", "15", "--dof", "25", "--locus", "30:50", "--dps", "8"], 0),
    ("solve", ["--elements", "12,19", "--point-mass", "27:1", "--dof", "31", "--cost", "1,4", "--dps", "8"], 0),
    ("verify", ["--poly=-2,0,1", "--root", "1.41421356"], 0),
    ("verify", ["--elements", "12", "19", "--dof", "31", "--root", "-0.7", "--dps", "8"], 1),
    ("sweep", ["--elements", "12,19", "--dof", "31", "--omega-range", "59:61", "--points", "2"], 0),
    ("search", ["--dof", "31", "--elements", "12"], 0),
    ("zeros", ["--dof", "31", "--range", "0:40", "--dps", "8"], 0),
    ("zeros", ["--dof", "31", "--damping", "--range", "0:40", "--dps", "8"], 0),
    ("model", ["--model", EXAMPLE], 0),
]


def run_json(capsys, command, argv):
    status = main([command, *argv, "--json"])
    out = capsys.readouterr().out
    return status, json.loads(out)


def test_every_command_has_a_valid_schema():
    for command in COMMANDS:
        doc = schema(command)
        assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        jsonschema.Draft202012Validator.check_schema(doc)
        validator(command)  # its references resolve


def numeric_strings(obj, key=None, path=""):
    """Paths of strings that are numbers (outside the text fields and a number's own "text"/"exact")."""
    import re

    from antires_sym.cli._common import TEXT_KEYS

    if isinstance(obj, dict):
        skip = (TEXT_KEYS - {"dofs", "load", "cost"}) | {"text", "exact", "enclosure", "schema"}
        return [p for k, v in obj.items() if k not in skip
                for p in numeric_strings(v, k, f"{path}.{k}")]
    if isinstance(obj, list):
        return [p for i, v in enumerate(obj) for p in numeric_strings(v, key, f"{path}[{i}]")]
    if isinstance(obj, str) and re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?(/\d+)?", obj.strip()):
        return [path]
    return []


@pytest.mark.parametrize("command, argv, status", RUNS, ids=[f"{c}-{i}" for i, (c, _, _) in enumerate(RUNS)])
def test_output_validates(capsys, command, argv, status):
    got, d = run_json(capsys, command, argv)
    assert got == status
    validate(command, d)
    assert numeric_strings(d) == []  # every number is a JSON number (value, text, exact)
    assert d["schema"] == "antires/1" and d["units"]["system"] in ("US", "none")
    # a failure after the result adds its error object; verify's "not verified" (exit 1) is a result, not an error
    assert ("error" in d) == (status != 0 and command != "verify")


def test_paper_output_validates(capsys):
    got, d = run_json(capsys, "paper", ["--dps", "15"])
    assert got == 0
    validate("paper", d)


@pytest.mark.parametrize("argv", [
    ["alpha", "--elements", "12", "--dof", "31", "--json", "--bogus"],  # a usage error
    ["alpha", "--elements", "12", "99", "--dof", "31", "--json"],  # bad input, before any result
    ["zeros", "--dof", "31", "--range", "9", "--json"],  # a malformed range
])
def test_error_objects_validate(capsys, argv):
    assert main(argv) == 2
    d = json.loads(capsys.readouterr().out)
    validate(argv[0], d)
    assert set(d) == {"schema", "error"} and d["error"]["exit"] == 2


def test_the_schemas_refuse_strings_for_numbers(capsys):
    """The schemas can fail: a number written as a string, a missing unit object, a wrong version."""
    _, d = run_json(capsys, "alpha", ["--elements", "12", "19", "--dof", "31", "--dps", "8"])
    for broken in ({**d, "omega": "60"}, {k: v for k, v in d.items() if k != "units"}, {**d, "schema": "antires/0"},
                   {**d, "roots": [{**d["roots"][0], "value": "-0.76"}]}):
        with pytest.raises(jsonschema.ValidationError):
            validate("alpha", broken)


def test_numbers_carry_value_text_and_exact(capsys):
    _, d = run_json(capsys, "alpha", ["--elements", "12", "19", "--dof", "31", "--dps", "8"])
    assert d["omega"] == {"value": 60.0, "text": "60", "exact": "60"}
    best = [r for r in d["roots"] if r["class"] == "antiresonance"][-1]
    assert best["value"]["text"] == "-0.76025257" and best["value"]["value"] == pytest.approx(-0.760252574311495)
    assert best["designed"][0]["unit"] == "lb ft^2"
    assert all("exact" in c for c in d["numerator"])


def test_number_of_a_negative_mpf():
    """mpmath's man_exp drops the sign: the encoding of a negative mpf kept it only in the text."""
    import mpmath

    from antires_sym._numbers import number, to_fraction

    assert number(mpmath.mpf("-0.5"), dps=3) == {"value": -0.5, "text": "-0.5"}
    assert to_fraction(mpmath.mpf(-3) / 4) == -0.75
