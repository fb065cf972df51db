"""Safe expressions, quantities with units and the line-aware YAML loader."""
from __future__ import annotations

import math

import pytest
import sympy

from regshock_net.core.errors import NetlistError, ParameterError
from regshock_net.core.expressions import parse_expression
from regshock_net.core.units import format_dimension, parse_quantity, to_si
from regshock_net.io.yaml_reader import LineDict, LineList, load_yaml, load_yaml_file

X, F = sympy.symbols("X f")
NAMES = {"X": X, "f": F, "a": sympy.Integer(3)}


def value(text: str, names=None) -> float:
    return float(parse_expression(text, NAMES if names is None else names))


# --- expressions -------------------------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    ("1 + 2 * 3", 7), ("(1 + 2) * 3", 9), ("2 ** 3 ** 2", 512), ("-2 ** 2", -4),
    ("(-2) ** 2", 4), ("10 / 4", 2.5), ("7 - 2 - 1", 4), ("+3", 3), ("--3", 3),
    ("a * 2", 6), ("2 ** -1", 0.5), ("a ** 0.5", math.sqrt(3)),
])
def test_arithmetic_and_precedence(text, expected):
    assert value(text) == pytest.approx(expected)


def test_integer_division_is_exact():
    assert parse_expression("1/3", {}) == sympy.Rational(1, 3)


@pytest.mark.parametrize("text, expected", [
    ("1.0e6", 1.0e6), ("1e-3", 1e-3), ("2.5E+2", 250.0), (".5", 0.5), ("1_000", 1000),
])
def test_scientific_notation(text, expected):
    assert value(text) == pytest.approx(expected)


def test_float_literal_is_sympy_float():
    expr = parse_expression("0.1", {})
    assert isinstance(expr, sympy.Float)
    assert expr == sympy.Float("0.1", 17)


def test_reserved_names_and_functions():
    assert parse_expression("pi", {}) == sympy.pi
    assert parse_expression("e", {}) == sympy.E
    assert value("sqrt(4) + abs(-2) + exp(0) + log(e)") == pytest.approx(6)
    assert value("sin(pi/2) + cos(0) + tan(0)") == pytest.approx(2)


def test_symbols_stay_symbolic():
    expr = parse_expression("5/f + 2*pi*X", NAMES)
    assert expr == 5 / F + 2 * sympy.pi * X


def test_numbers_in_names_are_accepted():
    assert value("k * 2", {"k": 1.5}) == 3.0


@pytest.mark.parametrize("text", [
    "__import__('os').system('x')", "().__class__", "a.b", "x[0]", "lambda: 1", "'s'",
    "[1, 2]", "{1: 2}", "(1, 2)", "[i for i in a]", "1 if a else 2", "a < 2", "a and 1",
    "7 % 2", "7 // 2", "a @ a", "~1", "not 1", "True", "None", "1j", "f'{a}'",
    "open('x')", "eval('1')", "sqrt(x=1)", "(a := 1)", "sqrt(*a)", "b'x'", "...",
])
def test_rejected_constructs(text):
    with pytest.raises(NetlistError, match="not allowed in expressions; use numbers"):
        parse_expression(text, {"a": sympy.Integer(1), "x": X})


def test_rejection_names_the_construct():
    with pytest.raises(NetlistError, match=r"attribute access"):
        parse_expression("a.b", {"a": X})
    with pytest.raises(NetlistError, match=r"subscript"):
        parse_expression("x[0]", {"x": X})
    with pytest.raises(NetlistError, match=r"lambda"):
        parse_expression("lambda: 1", {})
    with pytest.raises(NetlistError, match=r"string literal"):
        parse_expression("'s'", {})
    with pytest.raises(NetlistError, match=r"calling '__import__'|attribute access"):
        parse_expression("__import__('os').system('x')", {})


@pytest.mark.parametrize("text", [
    "2**10**10", "2**65", "2**-100", "x**1000", "(2**64)**64", "9**(8**8)",
])
def test_huge_powers_rejected(text):
    with pytest.raises(NetlistError, match="exponent|nested powers"):
        parse_expression(text, {"x": X})


def test_moderate_powers_allowed():
    assert value("2**64") == 2 ** 64
    assert parse_expression("x**2", {"x": X}) == X ** 2


def test_too_long_rejected():
    with pytest.raises(NetlistError, match="too long"):
        parse_expression("1+" * 600 + "1", {})


def test_deep_nesting_does_not_crash():
    with pytest.raises(NetlistError):
        parse_expression("-" * 999 + "1", {})
    with pytest.raises(NetlistError):
        parse_expression("(" * 300 + "1" + ")" * 300, {})


def test_undefined_name():
    with pytest.raises(NetlistError) as info:
        parse_expression("2*foo", {})
    assert str(info.value) == ("undefined name 'foo' in expression '2*foo'; "
                               "define it under parameters:")


def test_what_prefixes_message():
    with pytest.raises(NetlistError, match=r"^element 'load' field c: undefined name 'q'"):
        parse_expression("q", {}, what="element 'load' field c")


@pytest.mark.parametrize("text", ["1/0", "a/(a-a)", "log(0)", "0/0", "x/0"])
def test_division_by_zero(text):
    with pytest.raises(NetlistError, match="division by zero"):
        parse_expression(text, {"a": sympy.Integer(2), "x": X})


@pytest.mark.parametrize("text", ["", "   ", "1 +", "sqrt(1, 2)", "sqrt()", "sqrt"])
def test_malformed(text):
    with pytest.raises(NetlistError):
        parse_expression(text, {})


def test_non_string_expression_rejected():
    with pytest.raises(NetlistError):
        parse_expression(3, {})  # type: ignore[arg-type]


# --- quantities --------------------------------------------------------------------------

@pytest.mark.parametrize("text, unit, expected", [
    ("25 mm", "m", 0.025), ("1.21 kg*m^2", "kg*m^2", 1.21), ("10 N*m*s/rad", "N*m*s/rad", 10),
    ("90 deg", "rad", math.pi / 2), ("1 Hz", "Hz", 1), ("10 s", "s", 10),
    ("1.0e6 ohm", "ohm", 1e6), ("-3 N", "N", -3), ("2 g", "kg", 0.002), ("5 uF", "F", 5e-6),
    ("3 mH", "H", 3e-3), ("60 rpm", "rad/s", 2 * math.pi), ("2 V*s/rad", "V*s/rad", 2),
    ("1 kN/mm", "N/m", 1e6), ("0.5", None, 0.5), ("3 rad", "1", 3), ("25mm", "m", 0.025),
])
def test_quantity_conversion(text, unit, expected):
    result = parse_quantity(text, {}, unit=unit)
    assert float(result) == pytest.approx(expected, rel=1e-12)


def test_quantity_is_sympy_float():
    assert isinstance(parse_quantity("25 mm", {}), sympy.Float)


def test_numbers_are_si():
    assert parse_quantity(3, {}) == sympy.Integer(3)
    assert parse_quantity(2.5, {}, unit="m") == sympy.Float(2.5)


def test_expression_quantities():
    expr = parse_quantity("5/f", NAMES, unit="s")
    assert expr == 5 / F
    assert parse_quantity("1.0e6", {}) == sympy.Float("1.0e6", 17)


def test_dimension_mismatch_names_both():
    with pytest.raises(ParameterError) as info:
        parse_quantity("25 mm", {}, unit="N/m", what="element 'k1' field k")
    assert str(info.value) == ("element 'k1' field k: '25 mm' has dimension [length] "
                               "but k expects N/m ([mass]/[time]**2)")


def test_dimension_mismatch_without_what():
    with pytest.raises(ParameterError, match=r"\[time\].*kg"):
        parse_quantity("3 s", {}, unit="kg")


def test_unknown_unit():
    with pytest.raises(NetlistError, match=r"unknown unit 'xyz' in '3 xyz'"):
        parse_quantity("3 xyz", {})


@pytest.mark.parametrize("bad", [[1], {"a": 1}, None, True, False])
def test_wrong_type(bad):
    with pytest.raises(NetlistError, match="expected a number, a quantity like '25 mm' "
                                           "or an expression"):
        parse_quantity(bad, {})


def test_nonfinite_number():
    with pytest.raises(NetlistError):
        parse_quantity(float("nan"), {})


def test_unsafe_text_through_quantity():
    with pytest.raises(NetlistError, match="not allowed"):
        parse_quantity("__import__('os').system('x')", {})


def test_to_si():
    assert to_si("25 mm") == pytest.approx(0.025)
    assert to_si("1 min") == pytest.approx(60)
    assert to_si(4) == 4.0
    with pytest.raises(NetlistError):
        to_si("f")


def test_format_dimension():
    assert format_dimension({}) == "dimensionless"
    assert format_dimension({"[time]": -1}) == "1/[time]"
    assert format_dimension({"[length]": -1, "[mass]": 1, "[time]": -2}) == \
        "[mass]/([length]*[time]**2)"


# --- YAML --------------------------------------------------------------------------------

DOC = """\
regshock: 1
name: rig
parameters:
  lead: 25 mm
  big: 1.0e6
elements:
  - {name: a, type: mass, nodes: [x], m: 1}
  - name: b
    type: spring
"""


def test_yaml_lines():
    data = load_yaml(DOC)
    assert isinstance(data, LineDict) and data.line == 1
    assert data.key_lines["elements"] == 6
    assert data["parameters"].line == 4
    assert data["parameters"].key_lines == {"lead": 4, "big": 5}
    assert data["parameters"]["big"] == "1.0e6"
    elements = data["elements"]
    assert isinstance(elements, LineList) and elements.line == 7
    assert elements[0].line == 7 and isinstance(elements[0]["nodes"], LineList)
    assert elements[1].line == 8 and elements[1].key_lines["type"] == 9
    assert elements[1].line_of("missing") == 8


def test_yaml_plain_dict_behaviour():
    data = load_yaml("a: 1\nb: [1, 2]\n")
    assert data == {"a": 1, "b": [1, 2]}


def test_yaml_merge_keys():
    data = load_yaml("base: &b {x: 1, y: 2}\nd:\n  <<: *b\n  y: 3\n")
    assert data["d"] == {"x": 1, "y": 3}


def test_duplicate_keys():
    with pytest.raises(NetlistError) as info:
        load_yaml("a: 1\nb:\n  c: 1\n  c: 2\n", "net.yaml")
    assert info.value.line == 4
    assert str(info.value).startswith("net.yaml:4: duplicate key 'c'")


def test_syntax_error_has_file_and_line():
    with pytest.raises(NetlistError) as info:
        load_yaml("a: 1\nb: [1, 2\nc: 3\n", "net.yaml")
    assert str(info.value).startswith("net.yaml:")
    assert "YAML syntax error" in str(info.value)
    assert info.value.line is not None


@pytest.mark.parametrize("doc", [
    "a: !!python/object/apply:os.system ['touch {marker}']\n",
    "a: !!python/object/new:os.system ['touch {marker}']\n",
    "a: !!python/name:os.system\n",
    "- !!python/object:collections.OrderedDict {{}}\n",
])
def test_python_tags_rejected(doc, tmp_path):
    marker = tmp_path / "pwned"
    with pytest.raises(NetlistError, match="Python tags are not allowed") as info:
        load_yaml(doc.format(marker=marker), "evil.yaml")
    assert info.value.file == "evil.yaml" and info.value.line == 1
    assert not marker.exists()


def test_unknown_tag_rejected():
    with pytest.raises(NetlistError, match="unknown YAML tag '!foo'"):
        load_yaml("a: !foo 1\n")


def test_load_yaml_file(tmp_path):
    path = tmp_path / "n.yaml"
    path.write_text("x: 1\n", encoding="utf-8")
    assert load_yaml_file(path) == {"x": 1}
    with pytest.raises(NetlistError, match="cannot read .*missing.yaml"):
        load_yaml_file(tmp_path / "missing.yaml")


def test_empty_document():
    assert load_yaml("") is None


def test_long_text_is_shortened_in_messages():
    text = "1*" * 60 + "0.25 + foo"
    with pytest.raises(NetlistError) as info:
        parse_expression(text, {})
    assert "..." in str(info.value) and len(str(info.value)) < 200
    assert parse_expression("1*" * 60 + "0.25", {}) == sympy.Float("0.25", 17)
