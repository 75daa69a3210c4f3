"""The stubs (python/sphns/_sphns.pyi) against the extension: both constructors are made from one
table of arguments, sphns._sphns.OPTIONS (python/src/keywords.cpp), so the stubbed __init__ of
NeighbourSearch and of PointSets must have the table's names, order, defaults and annotations,
and the runtime signature's names, order, kinds (positional / keyword-only) and defaults."""

from __future__ import annotations

import ast
import pathlib

import pytest

import sphns
from sphns import _sphns

CLASSES = ["NeighbourSearch", "PointSets"]


def parameters(args: ast.arguments) -> list[dict]:
    """name, kind, default (the repr of its value; None: required) and annotation (source text;
    None: not annotated) of each parameter of a def, self included."""
    assert not args.posonlyargs and args.vararg is None and args.kwarg is None
    padded = [None] * (len(args.args) - len(args.defaults)) + list(args.defaults)
    listed = [(a, "positional", d) for a, d in zip(args.args, padded)]
    listed += [(a, "keyword", d) for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    return [
        {
            "name": a.arg,
            "kind": kind,
            "default": None if d is None else repr(ast.literal_eval(d)),
            "annotation": None if a.annotation is None else ast.unparse(a.annotation),
        }
        for a, kind, d in listed
    ]


def stubbed(name: str) -> list[dict]:
    """The parameters of the stub's NAME.__init__ after self."""
    tree = ast.parse((pathlib.Path(sphns.__file__).parent / "_sphns.pyi").read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == name)
    init = next(n for n in cls.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    return parameters(init.args)[1:]


def runtime(name: str) -> list[dict]:
    """The parameters of NAME.__init__ as pybind11's signature line in its docstring shows them
    (annotations are pybind11's C++ type names: left out)."""
    line = getattr(sphns, name).__init__.__doc__.splitlines()[0]
    init = ast.parse(f"def {line}: ...").body[0]
    return [dict(p, annotation=None) for p in parameters(init.args)[1:]]


def table() -> list[dict]:
    """The rows of OPTIONS in the form of parameters() (kinds: the runtime's)."""
    return [
        {
            "name": name,
            "default": None if default is None else repr(ast.literal_eval(default)),
            "annotation": ast.unparse(ast.parse(annotation, mode="eval").body),
        }
        for name, default, annotation, _ in _sphns.OPTIONS
    ]


def without(rows: list[dict], key: str) -> list[dict]:
    return [{k: v for k, v in row.items() if k != key} for row in rows]


def test_the_table_has_the_documented_arguments():
    names = [row[0] for row in _sphns.OPTIONS]
    assert names[:3] == ["radius", "method", "cell_size"] and "memory_limit" in names
    assert all(isinstance(row[3], str) and row[3] for row in _sphns.OPTIONS)


@pytest.mark.parametrize("name", CLASSES)
def test_the_stubbed_constructor_is_the_table(name):
    assert without(stubbed(name), "kind") == table()


@pytest.mark.parametrize("name", CLASSES)
def test_the_stubbed_constructor_is_the_runtime_signature(name):
    assert without(stubbed(name), "annotation") == without(runtime(name), "annotation")


@pytest.mark.parametrize("name", CLASSES)
def test_the_docstring_lists_the_table(name):
    doc = getattr(sphns, name).__doc__
    assert f"\n{name}(radius, *, method=" in doc
    for option, default, annotation, _ in _sphns.OPTIONS:
        entry = f"\n{option} : {annotation}" + ("" if default is None else f", default {default}")
        assert entry + "\n" in doc
