"""Each benchmark script runs in its CI-sized form (--quick), so that a renamed dependency (mpe2's simple_tag_v3 ->
v4) fails a test instead of a user. The figures themselves are not checked here (docs/benchmarks.md)."""

import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def _completed(script, *args, timeout=240):
    return subprocess.run(
        [sys.executable, str(BENCHMARKS / script), *args], capture_output=True, text=True, timeout=timeout
    )


def _run(script, *args, timeout=240):
    result = _completed(script, *args, timeout=timeout)
    assert result.returncode == 0, result.stderr[-2000:]
    return result.stdout


def test_bench_env_quick():
    pytest.importorskip("mpe2", reason="the [bench] extra (mpe2) is not installed")
    out = _run("bench_env.py", "--quick")
    assert "mpe2 simple_tag_v4" in out and "B=    8" in out


def test_bench_eval_quick():
    out = _run("bench_eval.py", "--quick")
    assert "| pure_pursuit | 1 | 4 |" in out and "| encircle | all | 4 |" in out


def test_bench_voronoi_ab_quick():
    out = _run("bench_voronoi_ab.py", "--quick", "--against", "HEAD")
    assert "| 8 |" in out


def test_bench_train_quick():
    out = _run("bench_train.py", "--quick")
    assert "MADDPG, bf16, 8 arenas" in out and "MADDPG update floor" in out


def test_bench_deploy_latency_quick():
    out = _run("bench_deploy_latency.py", "--quick")
    assert "| encircle | realistic | 0.20 |" in out and "| pure_pursuit | simulator | - |" in out
    assert "wrote" not in out  # the CI-sized run leaves the docs' figure and table alone


def test_learn_step_functions_quick():
    out = _run("learn_step_functions.py", "--quick")
    assert "MADDPG, PursuitEvasion-v0: project" in out and "TD3, Pendulum-v1: project" in out


def test_bench_peers_quick():
    pytest.importorskip("torchrl", reason="the [peers] extra (torchrl) is not installed")
    out = _run("bench_peers.py", "--quick", "--markdown", timeout=600)
    assert "| sb3-maddpg | 1 |" in out and "| TorchRL | 1 |" in out and "| TorchRL | 8 |" in out
    assert "not run: AgileRL: agilerl is not importable" in out and "constraints-agilerl.txt" in out


def test_bench_peers_quick_agilerl():
    """AgileRL's row, in AgileRL's own venv (benchmarks/constraints-agilerl.txt; docs/benchmarks.md); skipped
    elsewhere."""
    pytest.importorskip("agilerl", reason="AgileRL runs in a venv of its own (benchmarks/constraints-agilerl.txt)")
    out = _run("bench_peers.py", "--quick", "--markdown", "--only", "sb3-maddpg", "AgileRL", timeout=600)
    assert "| sb3-maddpg | 1 |" in out and "| AgileRL | 1 |" in out and "| AgileRL | 8 |" in out


def test_bench_peers_quick_benchmarl():
    """BenchMARL's row, in BenchMARL's own venv (benchmarks/constraints-benchmarl.txt; docs/benchmarks.md); skipped
    elsewhere."""
    pytest.importorskip(
        "benchmarl", reason="BenchMARL runs in a venv of its own (benchmarks/constraints-benchmarl.txt)"
    )
    out = _run("bench_peers.py", "--quick", "--markdown", "--only", "sb3-maddpg", "BenchMARL", timeout=600)
    assert "| sb3-maddpg | 1 |" in out and "| BenchMARL | 1 |" in out and "| BenchMARL | 8 |" in out


def test_bench_peers_quick_ablation_runs_only_when_named():
    """The sb3-maddpg ablations of the differences against AgileRL (docs/benchmarks.md) run in the project's venv."""
    ablations = ["sb3-maddpg-vanish", "sb3-maddpg-ortho", "sb3-maddpg-noreplace", "sb3-maddpg-factored"]
    out = _run("bench_peers.py", "--quick", "--markdown", "--only", "sb3-maddpg", *ablations, timeout=600)
    assert "| sb3-maddpg | 1 |" in out and all(f"| {name} | 1 |" in out for name in ablations)
    out = _run("bench_peers.py", "--quick", "--markdown", "--only", "sb3-maddpg", timeout=600)
    assert not any(name in out for name in ablations)


def test_bench_peers_unknown_name_is_an_error():
    """A misspelt implementation (the names are case-sensitive) stops the run with its name, instead of an empty
    table."""
    result = _completed("bench_peers.py", "--quick", "--only", "agilerl", timeout=60)
    assert result.returncode == 2
    assert "invalid choice: 'agilerl'" in result.stderr and "'AgileRL'" in result.stderr


def test_bench_peers_untimed_budget_is_an_error():
    """A speed run shorter than the random warm-up would time nothing and print 0 env-steps/s."""
    result = _completed("bench_peers.py", "--batched-steps", "400", "--only", "sb3-maddpg", timeout=60)
    assert result.returncode == 2
    assert "--batched-steps 400 must exceed --learning-starts 2000" in result.stderr
