"""Partial evaluation of a kernel's source on a known model-structure code (a compile-time tool).

The right-hand side is written once, for every model structure, with each model's contribution
behind a test of the structure code (``if nw != 0:``, ``if L.structure_fuel(structure) != 0:``).
numba types every branch of such a function before LLVM removes the dead ones, so a rigid body
paid the compile time of wheels, CMGs, the fuel ball and the devices. :func:`specialize` returns
the same function with the code fixed: every call ``accessor(structure)`` of one of the given
accessors becomes its value, every local name bound once to such a constant is replaced by it,
constant expressions are folded and the branches they decide are dropped. What remains is the
code of that structure alone, operation for operation as the general function runs it (so the
machine code and the results are the same bit for bit); only the compiler sees less.

Used through :func:`numba.extending.overload` on the literal structure code
(:mod:`polhode.models.equations`); a plain function of Python source in, Python function out.
"""
from __future__ import annotations

import ast
import inspect
import itertools
import linecache
import operator
import textwrap
from collections.abc import Callable
from typing import Any, TypeGuard

_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod, ast.BitAnd: operator.and_,
           ast.BitOr: operator.or_, ast.BitXor: operator.xor, ast.LShift: operator.lshift,
           ast.RShift: operator.rshift}
#: on the int and bool constants of :func:`_constant`
_COMPARE: dict[type[ast.cmpop], Callable[[Any, Any], bool]] = {
    ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt, ast.LtE: operator.le,
    ast.Gt: operator.gt, ast.GtE: operator.ge}
_COUNTER = itertools.count()


def _constant(node: ast.AST) -> TypeGuard[ast.Constant]:
    return isinstance(node, ast.Constant) and isinstance(node.value, (bool, int))


class _Fold(ast.NodeTransformer):
    """Accessor calls -> constants, constant names -> constants, constant expressions and
    branches folded."""

    def __init__(self, param, value, accessors, namespace, constants):
        self.param, self.value = param, value
        self.accessors = accessors
        self.namespace = namespace
        self.constants = constants

    def _resolve(self, node):
        """The object a ``name`` or ``module.name`` expression names in the function's globals."""
        if isinstance(node, ast.Name):
            return self.namespace.get(node.id)
        if isinstance(node, ast.Attribute):
            base = self._resolve(node.value)
            return getattr(base, node.attr, None) if base is not None else None
        return None

    def visit_Call(self, node):
        self.generic_visit(node)
        if (len(node.args) == 1 and not node.keywords and isinstance(node.args[0], ast.Name)
                and node.args[0].id == self.param):
            func = self._resolve(node.func)
            for accessor in self.accessors:
                if func is accessor:
                    py = getattr(accessor, "py_func", accessor)
                    return ast.copy_location(ast.Constant(int(py(self.value))), node)
        return node

    def visit_Name(self, node):
        if isinstance(node.ctx, ast.Load) and node.id in self.constants:
            return ast.copy_location(ast.Constant(self.constants[node.id]), node)
        return node

    def visit_BinOp(self, node):
        self.generic_visit(node)
        op = _BINARY.get(type(node.op))
        if op is not None and _constant(node.left) and _constant(node.right):
            return ast.copy_location(ast.Constant(op(node.left.value, node.right.value)), node)
        return node

    def visit_Compare(self, node):
        self.generic_visit(node)
        if len(node.ops) == 1 and _constant(node.left) and _constant(node.comparators[0]):
            op = _COMPARE.get(type(node.ops[0]))
            if op is not None:
                return ast.copy_location(
                    ast.Constant(bool(op(node.left.value, node.comparators[0].value))), node)
        return node

    def visit_BoolOp(self, node):
        self.generic_visit(node)
        if all(_constant(v) for v in node.values):
            fold = all if isinstance(node.op, ast.And) else any
            return ast.copy_location(ast.Constant(fold(v.value for v in node.values)), node)
        return node

    def visit_If(self, node):
        self.generic_visit(node)
        if _constant(node.test):
            kept = node.body if node.test.value else node.orelse
            return kept or [ast.copy_location(ast.Pass(), node)]
        return node


def _single_constants(func_def, param):
    """Local names assigned exactly once in the function, at its top level, to an int constant
    (after folding), and never elsewhere."""
    counts: dict[str, int] = {}
    for node in ast.walk(func_def):
        targets = []
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, (ast.AugAssign, ast.AnnAssign, ast.For)):
            targets = [node.target]
        for target in targets:
            for name in ast.walk(target):
                if isinstance(name, ast.Name) and isinstance(name.ctx, ast.Store):
                    counts[name.id] = counts.get(name.id, 0) + 1
    found = {}
    for stmt in func_def.body:
        if (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1
                and isinstance(stmt.targets[0], ast.Name) and _constant(stmt.value)
                and counts.get(stmt.targets[0].id) == 1 and stmt.targets[0].id != param):
            found[stmt.targets[0].id] = stmt.value.value
    return found


def specialize(func, param, value, accessors):
    """``func`` (a plain Python function, or a numba dispatcher's ``py_func``) with its argument
    ``param`` fixed to the integer ``value`` for every call of the functions ``accessors`` on it.

    The returned function keeps the signature (``param`` is still passed, and still reaches the
    functions it calls) and the globals of ``func``; its source is registered with
    :mod:`linecache`, so tracebacks and numba's messages show it. Decorators are dropped.
    """
    func = getattr(func, "py_func", func)
    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    func_def = tree.body[0]
    if not isinstance(func_def, ast.FunctionDef):
        raise TypeError(f"specialize: {func!r} is not a function defined by 'def'")
    func_def.decorator_list = []
    namespace = func.__globals__
    constants: dict = {}
    while True:         # fold, collect the names that became constants, fold again with them
        _Fold(param, value, accessors, namespace, constants).visit(func_def)
        found = _single_constants(func_def, param)
        if found.keys() <= constants.keys():
            break
        constants.update(found)
    ast.fix_missing_locations(tree)
    source = ast.unparse(tree) + "\n"
    filename = f"<polhode.specialize {func.__module__}.{func.__qualname__} {param}={value} " \
               f"#{next(_COUNTER)}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    scope: dict = {}
    exec(compile(source, filename, "exec"), namespace, scope)
    out = scope[func_def.name]
    out.__qualname__ = f"{func.__qualname__}[{param}={value}]"
    out.__doc__ = func.__doc__
    return out
