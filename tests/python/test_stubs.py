"""The type stubs of the extension (galileo/_core.pyi) name exactly what it defines."""
import ast
import inspect
import os

import galileo
from galileo import _core


def stub_names():
    path = os.path.join(os.path.dirname(galileo.__file__), "_core.pyi")
    tree = ast.parse(open(path).read())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name if isinstance(n, ast.FunctionDef) else n.target.id
                                  for n in node.body if isinstance(n, (ast.FunctionDef, ast.AnnAssign))}
    return top, members


def test_the_stubs_name_every_definition_of_the_extension():
    top, members = stub_names()
    defined = {n for n in dir(_core) if not n.startswith("__") or n == "__version__"}
    assert top == defined
    for cls, names in members.items():
        if cls == "Error":
            continue
        actual = {n for n, v in inspect.getmembers(getattr(_core, cls)) if not n.startswith("_")}
        assert names - {"__init__"} == actual, cls


def test_the_package_is_typed():
    assert os.path.exists(os.path.join(os.path.dirname(galileo.__file__), "py.typed"))
    for f in (galileo.solve, galileo.Problem.from_yaml, galileo.mpc.run, galileo.mpc.Mpc.update):
        assert "return" in f.__annotations__, f
