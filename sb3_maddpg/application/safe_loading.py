"""Opening model files from others without running code they carry.

An SB3 zip holds cloudpickled entries in its ``data`` member and ``vecnormalize.pkl`` is a pickle: unpickling
either can run any code the file's author put there. This module reads the same files without ``pickle.load``:

* the policy's weights (``policy.pth``) with ``torch.load(weights_only=True)``, which refuses anything but tensors
  and plain containers;
* the constructor data (policy class, observation and action spaces, ``policy_kwargs``) from the JSON text SB3
  writes beside each pickle in ``data`` (the readable ``:type:`` and first-level attributes), never from the
  ``:serialized:`` pickles themselves; the policy class is read from its pickle's opcodes
  (:mod:`pickletools`, which only lists them) and must be ``MADDPGPolicy`` or a subclass of it in sb3_maddpg;
* ``VecNormalize`` statistics with an unpickler that only builds the classes on :data:`VECNORMALIZE_GLOBALS`
  (the pattern of the Python docs' "Restricting Globals").

A file this path cannot read raises :class:`UntrustedModelError`, which says why and that ``--trust-model``
(``trust_model=True``) reads it by full unpickling; a broken file raises :class:`ModelFileError`. Both name the file.
"""

from __future__ import annotations

import base64
import binascii
import io
import json
import math
import pickle
import pickletools
import re
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from sb3_maddpg.application.safe_expressions import ACTIVATION_NAMES, OPTIMIZER_NAMES, resolve_name
from sb3_maddpg.maddpg import MADDPG_FORMAT_VERSION, MADDPGPolicy

__all__ = [
    "TRUST_MODEL_HINT",
    "VECNORMALIZE_GLOBALS",
    "ModelFileError",
    "UntrustedModelError",
    "load_policy_without_unpickling",
    "load_vecnormalize_without_unpickling",
    "read_model_data",
]

#: What every refusal tells the user to do if they trust the file.
TRUST_MODEL_HINT = (
    "reading it needs full unpickling, which runs any code the file carries: pass --trust-model "
    "(trust_model=True) only if you trust where the file came from"
)

#: The only classes and functions :func:`load_vecnormalize_without_unpickling` lets a pickle build.
VECNORMALIZE_GLOBALS: frozenset[tuple[str, str]] = frozenset(
    {
        ("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize"),
        ("stable_baselines3.common.running_mean_std", "RunningMeanStd"),
        ("gymnasium.spaces.box", "Box"),
        ("numpy", "dtype"),
        ("numpy", "ndarray"),
        ("numpy._core.multiarray", "_reconstruct"),
        ("numpy.core.multiarray", "_reconstruct"),
        ("numpy._core.multiarray", "scalar"),
        ("numpy.core.multiarray", "scalar"),
        ("numpy._core.numeric", "_frombuffer"),
        ("numpy.core.numeric", "_frombuffer"),
        ("numpy.random._pickle", "__generator_ctor"),
        ("numpy.random._pickle", "__bit_generator_ctor"),
        ("numpy.random._pickle", "__randomstate_ctor"),
        ("numpy.random._pcg64", "PCG64"),
        ("numpy.random._generator", "Generator"),
        # a used space's generator pickles its SeedSequence (numpy 2): data only, rebuilt by Cython's own unpickler
        ("numpy.random.bit_generator", "SeedSequence"),
        ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    }
)
_POLICY_MODULE_PREFIX = "sb3_maddpg."
_BOX_TYPE = "<class 'gymnasium.spaces.box.Box'>"
_ZIP_MEMBERS = ("data", "policy.pth")


class ModelFileError(ValueError):
    """A model or statistics file that is missing a part, truncated or not what it claims (names the file)."""


class UntrustedModelError(ValueError):
    """A file that only full unpickling could read; the message names it, says why and gives the flag."""


def _one_line(exc: BaseException, limit: int = 300) -> str:
    """An exception's message on one line (torch's span several), cut to ``limit`` characters."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _refuse(path: Path, why: str) -> UntrustedModelError:
    return UntrustedModelError(f"{path}: {why}; {TRUST_MODEL_HINT}")


def read_model_data(path: str | Path) -> dict[str, Any]:
    """The JSON ``data`` member of an SB3 zip, as JSON (no pickle is decoded).

    :param path: the model zip.
    :raises ModelFileError: if the file is not a zip, lacks ``data`` or ``policy.pth``, or ``data`` is not a JSON
        object.
    """
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            names = set(archive.namelist())
            missing = [name for name in _ZIP_MEMBERS if name not in names]
            if missing:
                raise ModelFileError(
                    f"{path}: not an SB3 model zip (no {' or '.join(missing)} in it; members: {sorted(names)})"
                )
            raw = archive.read("data")
    except (zipfile.BadZipFile, EOFError, OSError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise
        raise ModelFileError(f"{path}: not a readable zip file ({_one_line(exc)})") from None
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(f"{path}: its 'data' member is not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ModelFileError(f"{path}: its 'data' member is not a JSON object, got {type(data).__name__}")
    return data


def _pickled_global(serialized: str) -> tuple[str, str] | None:
    """``(module, name)`` if a base64 pickle is exactly one reference to a global (a class), else ``None``;
    reads the opcodes with :mod:`pickletools` and runs nothing."""
    try:
        raw = base64.b64decode(serialized, validate=True)
        ops = list(pickletools.genops(raw))
    except (binascii.Error, ValueError, TypeError):
        return None
    harmless = {"PROTO", "FRAME", "MEMOIZE", "STOP", "SHORT_BINUNICODE", "BINUNICODE", "UNICODE", "PUT", "BINPUT"}
    strings = [arg for op, arg, _ in ops if op.name in ("SHORT_BINUNICODE", "BINUNICODE", "UNICODE")]
    kinds = [op.name for op, _, _ in ops if op.name not in harmless]
    if kinds == ["STACK_GLOBAL"] and len(strings) == 2:
        return strings[0], strings[1]
    if kinds == ["GLOBAL"]:
        module, name = next(arg for op, arg, _ in ops if op.name == "GLOBAL").split(" ", 1)
        return module, name
    return None


def _policy_class(entry: Any, path: Path) -> type:
    import importlib

    if not isinstance(entry, dict) or not isinstance(entry.get(":serialized:"), str):
        raise ModelFileError(f"{path}: 'data' has no policy_class entry; not an SB3 model")
    found = _pickled_global(entry[":serialized:"])
    if found is None:
        raise _refuse(path, "its policy_class is not a plain class reference")
    module_name, class_name = found
    if not module_name.startswith(_POLICY_MODULE_PREFIX):
        raise _refuse(path, f"its policy class {module_name}.{class_name} is not one of sb3_maddpg's")
    try:
        cls = getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError):
        raise ModelFileError(f"{path}: its policy class {module_name}.{class_name} does not exist here") from None
    if not (isinstance(cls, type) and issubclass(cls, MADDPGPolicy)):
        raise ModelFileError(f"{path}: not a MADDPG model: its policy class is {module_name}.{class_name}")
    return cls


def _numbers(text: Any, count: int, what: str, path: Path) -> np.ndarray:
    """The values of a numpy ``str(array)`` (``"[[-1. -1.]\\n [ 1.  1.]]"``): brackets and spaces around numbers."""
    if not isinstance(text, str) or "..." in text:
        raise _refuse(path, f"the {what} bounds are not written out in its JSON")
    tokens = re.sub(r"[\[\]]", " ", text).split()
    try:
        values = np.array([float(token) for token in tokens], dtype=np.float64)
    except ValueError:
        raise _refuse(path, f"the {what} bounds {text[:60]!r} are not numbers") from None
    if values.size == 1 and count > 1:  # a scalar bound, broadcast as gymnasium does
        values = np.full(count, values[0])
    if values.size != count:
        raise ModelFileError(f"{path}: the {what} bounds have {values.size} values, the shape needs {count}")
    return values


def _box(entry: Any, what: str, path: Path) -> Any:
    from gymnasium import spaces

    if not isinstance(entry, dict) or entry.get(":type:") != _BOX_TYPE:
        kind = entry.get(":type:") if isinstance(entry, dict) else type(entry).__name__
        raise _refuse(path, f"its {what} is {kind}, not a gymnasium Box")
    try:
        raw_shape = entry["_shape"]  # a JSON list (SB3 stores JSON-able attributes as they are), else its str()
        shape = tuple(int(n) for n in (json.loads(raw_shape) if isinstance(raw_shape, str) else raw_shape))
        dtype = np.dtype(entry["dtype"])
    except (KeyError, TypeError, ValueError, json.JSONDecodeError):
        raise _refuse(path, f"its {what} has no readable shape and dtype") from None
    if not shape or any(n < 1 for n in shape) or dtype.kind != "f":
        raise ModelFileError(f"{path}: its {what} has shape {shape} and dtype {dtype}; expected a float Box")
    count = math.prod(shape)
    low = _numbers(entry.get("low"), count, what, path).reshape(shape)
    high = _numbers(entry.get("high"), count, what, path).reshape(shape)
    return spaces.Box(low=low.astype(dtype), high=high.astype(dtype), shape=shape, dtype=dtype)


_CLASS_REPR = re.compile(r"^<class '([\w.]+)'>$")


def _kwarg_value(value: Any, key: str, path: Path) -> Any:
    """A ``policy_kwargs`` value from the JSON: a JSON value, or the ``str`` SB3 wrote for a class (an activation
    or an optimiser of the allow-list of :mod:`sb3_maddpg.application.safe_expressions`)."""

    if not isinstance(value, str):
        return value
    match = _CLASS_REPR.match(value)
    if match is None:
        return value
    module, _, name = match.group(1).rpartition(".")
    if module.startswith("torch.nn.modules.") and name in ACTIVATION_NAMES:
        return resolve_name(f"nn.{name}")
    if module.startswith("torch.optim.") and name in OPTIMIZER_NAMES:
        return resolve_name(f"th.optim.{name}")
    raise _refuse(path, f"policy_kwargs[{key!r}] is the class {match.group(1)}, which is not on the allow-list")


def _policy_kwargs(entry: Any, path: Path) -> dict[str, Any]:
    if entry is None:
        return {}
    if not isinstance(entry, dict):
        raise ModelFileError(f"{path}: policy_kwargs must be a JSON object, got {entry!r}")
    kwargs = {key: value for key, value in entry.items() if not key.startswith(":")}
    if ":serialized:" in entry:  # not JSON as a whole: SB3 wrote each first-level value as JSON or as str()
        if entry.get(":type:") != "<class 'dict'>":
            raise _refuse(path, f"its policy_kwargs is a pickled {entry.get(':type:')}, not a dict")
        kwargs = {key: _kwarg_value(value, key, path) for key, value in kwargs.items()}
        for key, value in kwargs.items():
            if isinstance(value, str) and value.startswith("<"):
                raise _refuse(path, f"policy_kwargs[{key!r}] is {value[:60]!r}, which JSON does not hold")
    kwargs.pop("device", None)
    return kwargs


def load_policy_without_unpickling(path: str | Path, device: str = "cpu") -> Any:
    """Rebuild the ``MADDPGPolicy`` of a saved MADDPG zip from its JSON data and ``weights_only`` tensors.

    Gives the same networks as :func:`sb3_maddpg.maddpg.load_policy`, which unpickles the ``data`` entries.

    :param path: the ``.zip`` written by ``MADDPG.save``.
    :param device: torch device to put the networks on.
    :return: the policy in evaluation mode.
    :raises FileNotFoundError: if ``path`` does not exist.
    :raises ModelFileError: if the zip is broken, lacks ``data`` or ``policy.pth``, or is not a MADDPG model.
    :raises UntrustedModelError: if reading it needs unpickling (e.g. a policy class from outside sb3_maddpg).
    """
    import torch as th
    from stable_baselines3.common.utils import ConstantSchedule

    path = Path(path)
    data = read_model_data(path)
    version = data.get("maddpg_format_version", MADDPG_FORMAT_VERSION)
    if not isinstance(version, int) or version > MADDPG_FORMAT_VERSION:
        raise ModelFileError(
            f"{path}: saved with MADDPG format version {version!r}; this sb3_maddpg reads up to "
            f"{MADDPG_FORMAT_VERSION}: upgrade sb3_maddpg"
        )
    policy_class = _policy_class(data.get("policy_class"), path)
    observation_space = _box(data.get("observation_space"), "observation_space", path)
    action_space = _box(data.get("action_space"), "action_space", path)
    policy_kwargs = _policy_kwargs(data.get("policy_kwargs"), path)
    with zipfile.ZipFile(path) as archive:
        raw_weights = archive.read("policy.pth")
    try:
        state_dict = th.load(io.BytesIO(raw_weights), map_location=device, weights_only=True)
    except pickle.UnpicklingError as exc:
        # torch reports both a refused object and plain garbage as UnpicklingError; only the first needs trust
        refused = re.search(r"Unsupported[^.]*|GLOBAL [\w.]+", str(exc))
        if refused is not None:
            raise _refuse(path, f"its policy.pth holds more than tensors ({refused.group(0)})") from None
        raise ModelFileError(f"{path}: its policy.pth cannot be read ({_one_line(exc)})") from None
    except (RuntimeError, EOFError, ValueError, IndexError, KeyError) as exc:  # a garbled file, whatever torch says
        raise ModelFileError(f"{path}: its policy.pth cannot be read ({_one_line(exc)})") from None
    try:
        policy = policy_class(observation_space, action_space, ConstantSchedule(0.0), **policy_kwargs)
    except (TypeError, ValueError, AssertionError, RuntimeError) as exc:
        raise ModelFileError(
            f"{path}: its policy_kwargs {policy_kwargs!r} do not fit {policy_class.__name__}: {_one_line(exc)}"
        ) from None
    try:
        policy.load_state_dict(state_dict)
    except (RuntimeError, TypeError, KeyError) as exc:
        raise ModelFileError(f"{path}: its policy.pth does not fit the saved architecture ({_one_line(exc)})") from None
    policy = policy.to(device)
    policy.set_training_mode(False)
    return policy


class _RestrictedUnpickler(pickle.Unpickler):
    """Builds only the globals of :data:`VECNORMALIZE_GLOBALS`; anything else is refused before it is imported."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in VECNORMALIZE_GLOBALS:
            raise pickle.UnpicklingError(f"it references {module}.{name}, which is not a VecNormalize part")
        return super().find_class(module, name)


def load_vecnormalize_without_unpickling(path: str | Path) -> Any:
    """A ``VecNormalize`` saved by ``VecNormalize.save``, through an unpickler restricted to its own parts.

    :param path: the ``vecnormalize.pkl``.
    :return: the ``VecNormalize`` object (without its env), holding ``obs_rms``, ``clip_obs``, ``epsilon``.
    :raises UntrustedModelError: if the pickle references anything else.
    :raises ModelFileError: if it is truncated or not a ``VecNormalize``.
    """
    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    try:
        with open(path, "rb") as file:
            loaded = _RestrictedUnpickler(file).load()
    except pickle.UnpicklingError as exc:
        if "not a VecNormalize part" in str(exc):
            raise _refuse(path, str(exc)) from None
        raise ModelFileError(f"{path}: not a readable VecNormalize pickle ({_one_line(exc)})") from None
    except (EOFError, ValueError, TypeError, AttributeError, IndexError, KeyError) as exc:
        raise ModelFileError(
            f"{path}: not a readable VecNormalize pickle ({type(exc).__name__}: {_one_line(exc)})"
        ) from None
    if not isinstance(loaded, VecNormalize):
        raise ModelFileError(f"{path}: holds a {type(loaded).__name__}, not a VecNormalize")
    return loaded
