"""One pydantic validation error as one line of text, for every input this package validates with pydantic (the
curriculum callback's arguments, the deploy layer's fleet file): ``location: what is wrong, got value``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def describe_validation_error(error: Any, location: str, accepted_keys: Sequence[str] | None = None) -> str:
    """One entry of ``ValidationError.errors()`` as ``location: message, got value``.

    :param error: the entry (a mapping with ``loc``, ``type``, ``msg`` and ``input``).
    :param location: how the caller names ``error["loc"]`` (``"robots[1].serial"``); empty for the whole input
        (a model validator's message then stands alone).
    :param accepted_keys: for an unknown key (``extra_forbidden``), the keys accepted there, listed in the message.
    """
    kind = error["type"]
    if kind == "missing":
        return f"{location}: field required"
    if kind == "extra_forbidden":
        accepted = "" if accepted_keys is None else f"; accepted keys: {list(accepted_keys)}"
        return f"{location}: unknown key {error['loc'][-1]!r}{accepted}"
    message = error["msg"].removeprefix("Value error, ")
    if kind in ("value_error", "assertion_error"):
        return f"{location}: {message}" if location else message
    return f"{location}: {message}, got {error['input']!r}"
