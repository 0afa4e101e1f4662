"""The type stubs describe the module: every public name of the extension has a stub, every
class's public attributes and methods are in its stub and no stub names a missing one; the
package ships `py.typed`."""

import ast
from pathlib import Path

import granhydro
from granhydro import _granhydro

PACKAGE = Path(granhydro.__file__).parent


def stubs():
    tree = ast.parse((PACKAGE / "_granhydro.pyi").read_text())
    classes, functions = {}, set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} \
                | {n.target.id for n in node.body
                   if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
        elif isinstance(node, ast.FunctionDef):
            functions.add(node.name)
    return classes, functions


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_the_package_ships_py_typed_and_stubs():
    assert (PACKAGE / "py.typed").exists()
    assert (PACKAGE / "_granhydro.pyi").exists()


def test_every_name_has_a_stub_and_every_stub_a_name():
    classes, functions = stubs()
    module = {n for n in dir(_granhydro) if not n.startswith("__")}
    assert module == set(classes) | functions
    for name, members in classes.items():
        cls = getattr(_granhydro, name)
        if issubclass(cls, BaseException):
            continue  # kind and fields are set on each instance
        actual = public(n for n in dir(cls) if n not in dir(object))
        assert public(members) == actual, name
