"""The zoo's expression strings (``policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"``) read without
``eval``.

rl-baselines3-zoo ``eval``-s these strings, so a shared YAML can run any code when it is only validated. Here they
are parsed with :mod:`ast` and only this grammar is accepted:

* literals: numbers, strings, ``True`` / ``False`` / ``None``, lists, tuples and ``{key: value}`` mappings, and a
  leading ``-`` or ``+`` on a number;
* ``dict(key=value, ...)`` (keyword arguments only, as the zoo writes it);
* the names of :data:`ALLOWED_NAMES`: torch activations (``nn.ReLU``, ``th.nn.Tanh``, ``torch.nn.ELU`` ...) and
  optimisers (``th.optim.Adam`` ...), under the ``nn`` / ``th`` / ``torch`` prefixes the zoo's scope offers.

Anything else (another call, an attribute of something else, a comprehension, an operator) is refused with
:class:`ExpressionError`, naming the piece of the text that is not accepted.
"""

from __future__ import annotations

import ast
from typing import Any

__all__ = [
    "ACTIVATION_NAMES",
    "ALLOWED_NAMES",
    "OPTIMIZER_NAMES",
    "ExpressionError",
    "parse_expression",
    "resolve_name",
]

#: ``torch.nn`` activation classes an expression may name.
ACTIVATION_NAMES: tuple[str, ...] = (
    "CELU",
    "ELU",
    "GELU",
    "Hardswish",
    "Hardtanh",
    "Identity",
    "LeakyReLU",
    "Mish",
    "PReLU",
    "ReLU",
    "ReLU6",
    "SELU",
    "SiLU",
    "Sigmoid",
    "Softplus",
    "Softsign",
    "Tanh",
)
#: ``torch.optim`` optimiser classes an expression may name.
OPTIMIZER_NAMES: tuple[str, ...] = ("Adam", "AdamW", "Adamax", "NAdam", "RAdam", "RMSprop", "SGD")
_PREFIXES = {"nn": ("nn",), "th.nn": ("nn",), "torch.nn": ("nn",), "th.optim": ("optim",), "torch.optim": ("optim",)}
#: Every dotted name an expression may contain, e.g. ``"nn.ReLU"``, ``"th.nn.Tanh"``, ``"th.optim.Adam"``.
ALLOWED_NAMES: tuple[str, ...] = tuple(
    f"{prefix}.{name}"
    for prefix, (kind,) in _PREFIXES.items()
    for name in (ACTIVATION_NAMES if kind == "nn" else OPTIMIZER_NAMES)
)


class ExpressionError(ValueError):
    """An expression string outside the accepted grammar (the message names the refused piece)."""


def resolve_name(dotted: str) -> type:
    """The torch class of an allowed dotted name (``"nn.ReLU"`` -> ``torch.nn.ReLU``).

    :param dotted: one of :data:`ALLOWED_NAMES`.
    :raises ExpressionError: for any other name, listing the accepted class names.
    """
    prefix, _, name = dotted.rpartition(".")
    kind = _PREFIXES.get(prefix, (None,))[0]
    names = ACTIVATION_NAMES if kind == "nn" else OPTIMIZER_NAMES if kind == "optim" else ()
    if name not in names:
        raise ExpressionError(
            f"name {dotted!r} is not accepted; use nn.<activation> ({', '.join(ACTIVATION_NAMES)}) or "
            f"th.optim.<optimizer> ({', '.join(OPTIMIZER_NAMES)})"
        )
    import torch

    return getattr(torch.nn if kind == "nn" else torch.optim, name)


def _dotted(node: ast.expr) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = _dotted(node.value)
        return None if base is None else f"{base}.{node.attr}"
    return None


def _value(node: ast.expr, text: str) -> Any:
    if isinstance(node, ast.Constant) and not isinstance(node.value, bytes):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        operand = _value(node.operand, text)
        if isinstance(operand, int | float) and not isinstance(operand, bool):
            return -operand if isinstance(node.op, ast.USub) else operand
    elif isinstance(node, ast.List):
        return [_value(item, text) for item in node.elts]
    elif isinstance(node, ast.Tuple):
        return tuple(_value(item, text) for item in node.elts)
    elif isinstance(node, ast.Dict) and None not in node.keys:
        return {_key(key, text): _value(value, text) for key, value in zip(node.keys, node.values, strict=True)}
    elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
        if all(keyword.arg is not None for keyword in node.keywords):
            return {keyword.arg: _value(keyword.value, text) for keyword in node.keywords}
    elif isinstance(node, ast.Attribute | ast.Name):
        dotted = _dotted(node)
        if dotted is not None:
            return resolve_name(dotted)
    piece = ast.get_source_segment(text, node) or ast.dump(node)
    raise ExpressionError(
        f"{piece!r} is not accepted (only literals, dict(key=value, ...), nn.<activation> and th.optim.<optimizer>)"
    )


def _key(node: ast.expr, text: str) -> Any:
    key = _value(node, text)
    if isinstance(key, list | dict):
        raise ExpressionError(f"mapping key {ast.get_source_segment(text, node)!r} must be a string or a number")
    return key


def parse_expression(text: str) -> Any:
    """The value of a zoo expression string, without ``eval`` (see the module docstring for the grammar).

    :param text: the expression, e.g. ``"dict(net_arch=dict(pi=[64], qf=[64]), activation_fn=nn.Tanh)"``.
    :return: plain Python values (dict, list, tuple, numbers, strings, booleans, ``None``) and the named torch
        classes.
    :raises ExpressionError: for a syntax error or anything outside the grammar.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"expected an expression string, got {type(text).__name__} {text!r}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"{text!r} is not a Python expression ({exc.msg})") from None
    return _value(tree.body, text.strip())
