"""Each benchmark script runs in its CI-sized form (--quick), so that a renamed dependency (mpe2's simple_tag_v3 ->
v4) fails a test instead of a user. The figures themselves are not checked here (docs/benchmarks.md)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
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


def test_diagnose_speed_value_forces_the_value_the_actor_reads(tmp_path):
    """On an untrained "neighbours_speed" model (its run's config.yml beside it): a row per condition and value;
    a model of another observation is refused by name."""
    import json

    from pursuit_evasion import PursuitEvasionVecEnv
    from sb3_maddpg import MADDPG

    for observation in ("neighbours_speed", "standard"):
        env = PursuitEvasionVecEnv(n_envs=1, seed=0, observation=observation)
        run = tmp_path / observation
        run.mkdir()
        MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [8]}, seed=0).save(run / "best_model.zip")
        config = {"PursuitEvasion-Encircle-C3-v0": {"env_kwargs": {"observation": observation}}}
        (run / "config.yml").write_text(json.dumps(config))
    out = _run("diagnose_speed_value.py", str(tmp_path / "neighbours_speed"), "--episodes", "2", "--max-steps", "20")
    rows = [line for line in out.splitlines() if "neighbours_speed |" in line]
    assert [row.split("|")[2:4] for row in rows] == [
        [" 1 ", " its own "],
        [" 1 ", " 0 "],
        [" 1 ", " 1 "],
        [" 3 ", " its own "],
        [" 3 ", " 0 "],
        [" 3 ", " 1 "],
    ]
    refused = _completed("diagnose_speed_value.py", str(tmp_path / "standard"), "--episodes", "1")
    assert refused.returncode != 0 and "reads 'standard', not 'neighbours_speed'" in refused.stderr


def test_forced_speed_policy_acts_on_the_forced_value(tmp_path):
    import importlib.util

    from pursuit_evasion import PursuitEvasionVecEnv, make_config
    from sb3_maddpg import MADDPG
    from sb3_maddpg.application.policies import load_pursuer_policy

    spec = importlib.util.spec_from_file_location("diagnose_speed_value", BENCHMARKS / "diagnose_speed_value.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    env = PursuitEvasionVecEnv(n_envs=4, seed=0, observation="neighbours_speed", condition=3)
    MADDPG("MlpPolicy", env, buffer_size=10, policy_kwargs={"net_arch": [8]}, seed=0).save(tmp_path / "m.zip")
    model = load_pursuer_policy(tmp_path / "m.zip")
    obs, config = env.reset(), make_config(3)
    poses, evader = env.simulator.pursuers, env.simulator.evader
    forced = module.ForcedSpeedPolicy(model, 0.0).act(obs, poses, evader, config)
    told = obs.copy()
    told[..., 12] = 0.0
    np.testing.assert_array_equal(forced, model.act(told, poses, evader, config))
    assert not np.allclose(forced, model.act(obs, poses, evader, config))  # the value reaches the actor
