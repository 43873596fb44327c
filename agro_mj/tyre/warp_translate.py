"""Warp source generated from numba kernels' own Python source, so that the two share one
implementation of each law (`translate`).

The translator covers the subset the scalar tyre kernels are written in: float arithmetic,
comparisons, ``if``/``else`` statements and expressions, tuple returns and unpacking, calls
of other numba kernels, ``math`` functions, ``abs``/``min``/``max`` and ``P[I_NAME]`` reads
of the packed parameter array. Warp's literals are float32 (in ``wp.float64(0.1)`` too: the
literal is rounded to float32 first) and it refuses mixed precision, so every number and
module float constant becomes a float64 Warp constant of the source's header,
``_K<n> = wp.constant(wp.float64(x))``, and the int index constants ``I_*`` int literals.
``math.f`` becomes ``wp.f``; n-ary ``min``/``max`` nested ``wp.min``/``wp.max``;
``a = b = x`` one assignment each; ``f(...)[k]``, which Warp cannot index, a temporary;
``a if c else b`` ``wp.where(c, a, b)`` (both sides evaluated: the kernels are pure). A
kernel's argument ``P`` is a ``wp.array(dtype=wp.float64)``, every other argument a
``wp.float64``. Anything else is refused with a `WarpTranslationError` naming the construct,
the function, the file and the line.
"""

import ast
import inspect
import math
import textwrap

_NODES = (ast.FunctionDef, ast.arguments, ast.arg, ast.Return, ast.Assign, ast.AugAssign, ast.If, ast.Name,
          ast.Constant, ast.BinOp, ast.UnaryOp, ast.BoolOp, ast.Compare, ast.Call, ast.Attribute, ast.Subscript,
          ast.Tuple, ast.IfExp, ast.Load, ast.Store, ast.Add, ast.Sub, ast.Mult, ast.Div, ast.USub, ast.UAdd,
          ast.Not, ast.And, ast.Or, ast.Eq, ast.NotEq, ast.Lt, ast.LtE, ast.Gt, ast.GtE)
"""The syntax the translator knows; any other node is refused."""
_MATH_CONSTANTS = {"pi": math.pi, "e": math.e}
_MATH_FUNCTIONS = {"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp", "log", "pow", "floor"}


class WarpTranslationError(ValueError):
    """A construct of a numba kernel that the Warp translator cannot translate."""


def is_kernel(obj) -> bool:
    """Whether ``obj`` is a numba-compiled function (a dispatcher with its Python ``py_func``)."""
    return callable(obj) and inspect.isfunction(getattr(obj, "py_func", None))


def _wp(name: str) -> ast.Attribute:
    return ast.Attribute(value=ast.Name("wp", ast.Load()), attr=name, ctx=ast.Load())


class _Function(ast.NodeTransformer):
    """One kernel's ``FunctionDef`` rewritten for Warp; ``callees`` collects the kernels it calls."""

    def __init__(self, py_func, constants):
        self.py_func = py_func
        self.file = inspect.getsourcefile(py_func)
        self.first_line = py_func.__code__.co_firstlineno
        self.globals = py_func.__globals__
        self.callees = []
        self.pending = []  # temporaries to assign before the statement being translated
        self.n_temp = 0
        self.in_index = False
        self.constants = constants  # float value -> the name of its Warp constant, shared by all functions

    def f64(self, value) -> ast.Name:
        name = self.constants.setdefault(float(value), f"_K{len(self.constants)}")
        return ast.Name(name, ast.Load())

    def fail(self, node, what: str):
        line = self.first_line + getattr(node, "lineno", 1) - 1
        raise WarpTranslationError(f"{self.file}:{line}: cannot translate {what} in {self.py_func.__name__}")

    def translate(self) -> ast.FunctionDef:
        tree = ast.parse(textwrap.dedent(inspect.getsource(self.py_func)))
        fn = tree.body[0]
        for node in ast.walk(fn):
            if not isinstance(node, _NODES) and not (isinstance(node, ast.Expr) and node is fn.body[0]):
                self.fail(node, f"a {type(node).__name__}")
        if fn.args.vararg or fn.args.kwarg or fn.args.kwonlyargs or fn.args.defaults or fn.args.posonlyargs:
            self.fail(fn, "optional, keyword-only or variable arguments")
        self.locals = {a.arg for a in fn.args.args} | {
            n.id for n in ast.walk(fn) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
        body = fn.body[1:] if _is_docstring(fn.body[0]) else fn.body
        for a in fn.args.args:
            a.annotation = (ast.Call(func=_wp("array"), args=[], keywords=[ast.keyword("dtype", _wp("float64"))])
                            if a.arg == "P" else _wp("float64"))
        fn.decorator_list = [_wp("func")]
        fn.returns = None
        fn.body = self.statements(body)
        return fn

    def statements(self, body):
        out = []
        for stmt in body:
            if isinstance(stmt, ast.Expr):
                self.fail(stmt, "an expression statement")
            split = [stmt]
            if isinstance(stmt, ast.Assign) and len(stmt.targets) > 1:  # a = b = x -> a = x; b = a
                if not all(isinstance(t, ast.Name) for t in stmt.targets):
                    self.fail(stmt, "a chained assignment to a tuple")
                first = stmt.targets[0].id
                split = [ast.copy_location(ast.Assign(targets=[stmt.targets[0]], value=stmt.value), stmt)] + [
                    ast.copy_location(ast.Assign(targets=[t], value=ast.Name(first, ast.Load())), stmt)
                    for t in stmt.targets[1:]]
            for s in split:
                if isinstance(s, ast.If):
                    s.test = self.visit(s.test)
                else:
                    s = self.visit(s)
                out.extend(self.pending)  # the temporaries of this statement (or of the if's test) first
                self.pending = []
                if isinstance(s, ast.If):
                    s.body, s.orelse = self.statements(s.body), self.statements(s.orelse)
                out.append(s)
        return out

    def visit_Constant(self, node):
        if isinstance(node.value, bool):
            return node
        if not isinstance(node.value, int | float):
            self.fail(node, f"the constant {node.value!r}")
        return node if self.in_index else self.f64(node.value)

    def visit_Name(self, node):
        if node.id in self.locals or isinstance(node.ctx, ast.Store):
            return node
        if node.id not in self.globals:
            self.fail(node, f"the name {node.id!r} (a builtin outside abs/min/max calls)")
        value = self.globals[node.id]
        if is_kernel(value):
            self.fail(node, f"the kernel {node.id!r} used as a value")
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(node, f"the global {node.id!r} of type {type(value).__name__}")
        if isinstance(value, int) and self.in_index:
            return ast.Constant(value)
        if self.in_index:
            self.fail(node, f"the float {node.id!r} as an index")
        return self.f64(value)

    def visit_UnaryOp(self, node):
        operand = self.visit(node.operand)
        if isinstance(node.op, ast.USub) and isinstance(operand, ast.Name) and operand.id not in self.locals:
            value = next(v for v, name in self.constants.items() if name == operand.id)
            return self.f64(-value)
        return ast.UnaryOp(op=node.op, operand=operand)

    def visit_IfExp(self, node):  # Warp's own conditional expression mistranslates ``p = a if c else b; p = f(p)``
        return ast.Call(func=_wp("where"), args=[self.visit(node.test), self.visit(node.body), self.visit(node.orelse)],
                        keywords=[])

    def visit_Compare(self, node):
        if len(node.ops) != 1:
            self.fail(node, "a chained comparison")
        return self.generic_visit(node)

    def visit_Subscript(self, node):
        if isinstance(node.slice, ast.Slice):
            self.fail(node, "a slice")
        value = self.visit(node.value)
        outer, self.in_index = self.in_index, True
        index = self.visit(node.slice)
        self.in_index = outer
        if isinstance(value, ast.Call):  # Warp indexes no call's result: through a temporary
            name = f"_t{self.n_temp}"
            self.n_temp += 1
            self.pending.append(ast.Assign(targets=[ast.Name(name, ast.Store())], value=value, lineno=node.lineno))
            value = ast.Name(name, ast.Load())
        return ast.Subscript(value=value, slice=index, ctx=node.ctx)

    def visit_Attribute(self, node):
        if not (isinstance(node.value, ast.Name) and node.value.id == "math" and node.attr in _MATH_CONSTANTS):
            self.fail(node, f"the attribute {ast.unparse(node)!r}")
        return self.f64(_MATH_CONSTANTS[node.attr])

    def visit_Call(self, node):
        if node.keywords:
            self.fail(node, "a call with keyword arguments")
        args = [self.visit(a) for a in node.args]
        f = node.func
        if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id == "math":
            if f.attr not in _MATH_FUNCTIONS:
                self.fail(node, f"math.{f.attr}")
            return ast.Call(func=_wp(f.attr), args=args, keywords=[])
        if not isinstance(f, ast.Name) or f.id in self.locals:
            self.fail(node, f"the call {ast.unparse(node.func)}(...)")
        if f.id == "abs" and len(args) == 1:
            return ast.Call(func=_wp("abs"), args=args, keywords=[])
        if f.id in ("min", "max") and len(args) >= 2:
            out = args[0]
            for a in args[1:]:
                out = ast.Call(func=_wp(f.id), args=[out, a], keywords=[])
            return out
        target = self.globals.get(f.id)
        if not is_kernel(target):
            self.fail(node, f"the call {f.id}(...) (not a numba kernel, abs, min or max)")
        self.callees.append(target)
        return ast.Call(func=ast.Name(target.py_func.__name__, ast.Load()), args=args, keywords=[])


def _is_docstring(stmt) -> bool:
    return isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant) and isinstance(stmt.value.value, str)


def translate(entry) -> str:
    """Warp source (float64 constants, then ``wp.func`` definitions, callees first; ``wp`` is
    warp) of the numba kernel ``entry`` and of every kernel it calls, from their Python source."""
    done, order, constants = {}, [], {}

    def visit(kernel):
        name = kernel.py_func.__name__
        if name in done:
            if done[name] is not kernel:
                raise WarpTranslationError(f"two kernels named {name!r}: {done[name].py_func.__module__} and "
                                           f"{kernel.py_func.__module__}")
            return
        done[name] = kernel
        fn = _Function(kernel.py_func, constants)
        tree = fn.translate()
        for callee in fn.callees:
            visit(callee)
        order.append(ast.unparse(ast.fix_missing_locations(tree)))

    if not is_kernel(entry):
        raise WarpTranslationError(f"{entry!r} is not a numba kernel")
    visit(entry)
    header = "".join(f"{name} = wp.constant(wp.float64({value!r}))\n" for value, name in constants.items())
    return header + "\n\n" + "\n\n\n".join(order) + "\n"
