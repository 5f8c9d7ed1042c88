"""Metric expressions over a solution, e.g. 'max(cyl.pA) / 1e5' or 'integral(shaft.P) / E_in_J'.

An expression is read with Python's parser and evaluated by walking its tree: only numbers, + - * / **,
the reductions and elementwise functions below, the time `t`, dotted variable names of the solution (SI time
series) and the named metrics (scalars) are allowed, so a spec file can never run code.
"""
from __future__ import annotations

import ast

import numpy as np

REDUCE = {
    "max": np.max, "min": np.min, "mean": np.mean, "ptp": np.ptp, "absmax": lambda v: np.max(np.abs(v)),
    "rms": lambda v: np.sqrt(np.mean(np.square(v))), "final": lambda v: np.asarray(v)[-1],
    "initial": lambda v: np.asarray(v)[0], "std": np.std,
}
ELEMENTWISE = {"abs": np.abs, "sqrt": np.sqrt, "exp": np.exp, "log": np.log, "log10": np.log10}
FUNCTIONS = sorted([*REDUCE, *ELEMENTWISE, "integral"])
_OPS = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide, ast.Pow: np.power}


def is_expression(text: str) -> bool:
    """A metric string that is an expression rather than a name or 'reduction:variable'."""
    return any(c in text for c in "()+-*/ ")


def _dotted(node) -> str | None:
    """'cyl.rod.x' for Attribute(Attribute(Name('cyl'), 'rod'), 'x'); None for anything else."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        head = _dotted(node.value)
        return None if head is None else f"{head}.{node.attr}"
    return None


class Expression:
    """A parsed metric expression: .names (the variables and named metrics it reads), .evaluate(lookup, t)."""

    def __init__(self, text: str):
        self.text = text
        try:
            self.tree = ast.parse(text.strip(), mode="eval").body
        except SyntaxError as exc:
            raise ValueError(f"expression {text!r}: not valid ({exc.msg})") from None
        self.names: list[str] = []
        self._check(self.tree)

    def _check(self, node):
        if isinstance(node, ast.Constant):
            if not isinstance(node.value, (int, float)) or isinstance(node.value, bool):
                raise ValueError(f"expression {self.text!r}: only numbers may appear as constants")
        elif isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            self._check(node.left)
            self._check(node.right)
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            self._check(node.operand)
        elif isinstance(node, ast.Call):
            name = _dotted(node.func)
            if name not in FUNCTIONS or len(node.args) != 1 or node.keywords:
                raise ValueError(f"expression {self.text!r}: {name or 'this call'}(...) is not a function of one "
                                 f"argument here; known: {', '.join(FUNCTIONS)}")
            self._check(node.args[0])
        elif _dotted(node) is not None:
            if _dotted(node) not in self.names:
                self.names.append(_dotted(node))
        else:
            raise ValueError(f"expression {self.text!r}: '{ast.unparse(node)}' is not allowed (numbers, + - * / **, "
                             f"{', '.join(FUNCTIONS)} and variable names only)")

    def evaluate(self, lookup, t) -> float:
        """The value with lookup(name) -> array or scalar and t the time points; a scalar is required."""
        value = np.asarray(self._eval(self.tree, lookup, t))
        if value.ndim != 0:
            raise ValueError(f"expression {self.text!r} is a time series; reduce it, e.g. max(...) or final(...)")
        return float(value)

    def _eval(self, node, lookup, t):
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.BinOp):
            return _OPS[type(node.op)](self._eval(node.left, lookup, t), self._eval(node.right, lookup, t))
        if isinstance(node, ast.UnaryOp):
            value = self._eval(node.operand, lookup, t)
            return -value if isinstance(node.op, ast.USub) else value
        if isinstance(node, ast.Call):
            name, arg = _dotted(node.func), self._eval(node.args[0], lookup, t)
            if name == "integral":
                return float(np.trapezoid(np.broadcast_to(arg, np.shape(t)), t))
            if name in REDUCE:
                return float(REDUCE[name](arg))
            return ELEMENTWISE[name](arg)
        name = _dotted(node)
        return t if name in ("t", "time") else lookup(name)
