"""Shared test setup: one torch thread (the test machine's cores are shared)."""

import pytest
import torch as th


@pytest.fixture(autouse=True, scope="session")
def _single_torch_thread() -> None:
    th.set_num_threads(1)
