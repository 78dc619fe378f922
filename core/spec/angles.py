"""Angles written as arithmetic on numbers and ``pi`` (``-pi/6``, ``2*pi/3``), without ``eval``.

The expression is parsed with :mod:`ast` and only number literals, the name ``pi``, unary
``+``/``-`` and the binary ``+ - * / **`` are accepted; anything else (names, calls,
attributes, subscripts) is refused, so nothing in a spec can execute code.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type[ast.unaryop], Callable[[float], float]] = {
    ast.UAdd: operator.pos,
    ast.USub: operator.neg,
}
_MAX_LENGTH = 100  # an angle needs no more; keeps ``9**9**9``-style abuse out with the check below


def parse_angle(text: str) -> float:
    """Value of an angle expression such as ``-pi/6``; raises ``ValueError`` saying why not."""
    if len(text) > _MAX_LENGTH:
        raise ValueError(f"angle expression longer than {_MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        raise ValueError(
            f"{text!r} is not an angle: write a number or arithmetic on numbers and pi, "
            "such as -pi/6"
        ) from None
    value = _evaluate(tree.body, text)
    if not math.isfinite(value):
        raise ValueError(f"angle {text!r} is not a finite number")
    return value


def _evaluate(node: ast.AST, text: str) -> float:
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return float(node.value)  # type: ignore[arg-type]  # an int or float, as checked
    if isinstance(node, ast.Name) and node.id == "pi":
        return math.pi
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_evaluate(node.operand, text))
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left, right = _evaluate(node.left, text), _evaluate(node.right, text)
        if isinstance(node.op, ast.Pow) and abs(right) > 64:
            raise ValueError(f"angle {text!r}: exponent {right:g} is out of range")
        try:
            return float(_BINARY[type(node.op)](left, right))
        except (ZeroDivisionError, OverflowError):
            raise ValueError(f"angle {text!r} does not evaluate to a finite number") from None
    raise ValueError(
        f"{text!r} is not an angle: only numbers, pi, + - * / ** and parentheses are accepted"
    )
