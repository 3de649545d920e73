"""Shared test setup: numpy's AVX2 kernels on every machine, and one torch thread (the test machine's cores are
shared)."""

import os

# numpy picks its SIMD kernels by CPU when it is imported; its AVX-512 ones (dispatch targets X86_V4 and up) round
# some float64 math in the last bit differently from the AVX2 ones, enough for a long chaotic episode to take another
# path. The shipped agents' tables, which tests/test_trained_agents.py replays episode for episode, were made with the
# AVX2 kernels, so the tests use them on every machine (a target the CPU lacks is ignored). It must be set before
# anything imports numpy: pytest loads this file before the test modules.
AVX512_TARGETS = "X86_V4,AVX512_ICL,AVX512_SPR"  # numpy 2.4's names (constraints.txt); elsewhere ignored
if "NPY_DISABLE_CPU_FEATURES" not in os.environ and "NPY_ENABLE_CPU_FEATURES" not in os.environ:  # numpy refuses both
    os.environ["NPY_DISABLE_CPU_FEATURES"] = AVX512_TARGETS

import pytest  # noqa: E402
import torch as th  # noqa: E402

try:
    from numpy._core._multiarray_umath import __cpu_features__  # noqa: E402
except ImportError:  # numpy 1.x
    __cpu_features__ = {}

if os.environ.get("NPY_DISABLE_CPU_FEATURES") == AVX512_TARGETS and __cpu_features__.get("X86_V4"):
    raise RuntimeError("numpy was imported before tests/conftest.py could select its AVX2 kernels")


@pytest.fixture(autouse=True, scope="session")
def _single_torch_thread() -> None:
    th.set_num_threads(1)
