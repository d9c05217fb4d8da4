"""avoidd.files.reader's YAML loader (its faster resolving and building) reads documents as PyYAML's safe loader."""

from __future__ import annotations

import math
from typing import Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.files.reader import parse_yaml

TRICKY = [
    "[1.5, -2.5e+3, 1_000.5, .inf, -.inf, .NaN, 1:30.5, +.5, 1., !!float '3', !!float 4, 0.1e-2, -0.0, 685.230_15e+03]",
    "[1, 0x1f, 0o17, 017, 1_000, 1:30, -0b101, ~, null, Null, '', true, no, Yes, off]",
    "[2001-12-14, 2001-12-14t21:59:43.10-05:00, 2002-12-14 21:59:43.10 -5]",
    "a: &x [1, 2.5]\nb: *x\nc: {<<: {k: 1.5}, j: 2}\nd: [*x, *x]",
    "- !!set {a, b}\n- !!omap [a: 1, b: 2]\n- !!pairs [a: 1, a: 2]\n- !!binary aGVsbG8=\n- !!str 1.5\n- '1.5'",
    "obstacles:\n- type: polygon\n  points:\n  - [-3.911, 11.47]\n  - [-11.257, 5.971]\n  - [1e3, 2]\n",
    "x",
]


def same(a: Any, b: Any) -> bool:
    """Equal, NaN included (nan != nan), and of the same types."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    return type(a) is type(b) and a == b


@pytest.mark.parametrize("text", TRICKY)
def test_tricky_scalars_read_as_pyyaml_reads_them(text: str) -> None:
    assert same(parse_yaml(text, "t.yaml"), yaml.load(text, Loader=yaml.CSafeLoader))


def test_an_alias_is_one_object() -> None:
    doc = parse_yaml("a: &x [1, 2.5]\nb: *x\n", "t.yaml")
    assert doc["a"] is doc["b"]


values = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**20), 10**20) | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda children: st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=5), children, max_size=5),
    max_leaves=30,
)


@settings(max_examples=200, deadline=None)
@given(values, st.booleans())
def test_any_dumped_document_reads_as_pyyaml_reads_it(doc: Any, flow: bool) -> None:
    text = yaml.safe_dump(doc, default_flow_style=flow)
    assert same(parse_yaml(text, "t.yaml"), yaml.load(text, Loader=yaml.CSafeLoader))
