"""benchmarks/bench_time_to_result.py reads a run's summary the way the docs say (a fabricated run)."""

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_time_to_result.py"


def _module():
    spec = importlib.util.spec_from_file_location("bench_time_to_result", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(tmp_path, rates):
    run = tmp_path / "run"
    run.mkdir()
    entry = "PursuitEvasion-Encircle-C3-v0:\n  n_envs: 8\n  gradient_steps: 2\n  train_freq: 1\n"
    (run / "config.yml").write_text(entry)
    lines = ["timesteps,session_time_s,eval_capture_rate"]
    lines += [f"{37500 * (k + 1)},{600 * (k + 1)},{rate}" for k, rate in enumerate(rates)]
    (run / "summary.csv").write_text("\n".join(lines) + "\n")
    return run


def test_first_evaluation_at_the_target_gives_minutes_steps_and_updates(tmp_path):
    result = _module().time_to_result(_run(tmp_path, [0.2, 0.931, 0.94, 0.5]), 0.932)
    assert result["reached"] and result["env_steps"] == 112500 and result["gradient_steps"] == 28125
    assert result["wall_min"] == 30.0 and result["capture_rate"] == 0.94


def test_a_run_that_never_reaches_the_target_says_so(tmp_path):
    result = _module().time_to_result(_run(tmp_path, [0.2, 0.5]), 0.932)
    assert not result["reached"] and result["best_capture_rate"] == 0.5 and result["env_steps"] == 75000


def test_a_resumed_run_counts_the_minutes_of_every_session(tmp_path):
    run = _run(tmp_path, [0.2, 0.5])
    with (run / "summary.csv").open("a") as summary:  # resumed: session_time_s starts again
        summary.write("112500,300,0.6\n150000,540,0.95\n")
    result = _module().time_to_result(run, 0.932)
    assert result["reached"] and result["env_steps"] == 150000 and result["wall_min"] == (1200 + 540) / 60
    result = _module().time_to_result(run, 0.99)
    assert not result["reached"] and result["wall_min"] == (1200 + 540) / 60


def test_sessions_come_from_run_json_where_the_time_does_not_drop(tmp_path):
    """A first session with one row (300 s) and a resumed one whose first row comes later (320 s): no drop in
    session_time_s, but run.json's from_steps says where the second session began; an unwritten time repeats."""
    import json

    run = _run(tmp_path, [0.2])
    (run / "summary.csv").write_text(
        "timesteps,session_time_s,eval_capture_rate\n37500,300,0.2\n75000,320,0.5\n112500,,\n"
    )
    (run / "run.json").write_text(json.dumps({"sessions": [{"from_steps": 0}, {"from_steps": 37500}]}))
    result = _module().time_to_result(run, 0.932)
    assert not result["reached"] and result["wall_min"] == (300 + 320) / 60


def test_a_run_evaluated_in_several_conditions_is_read_in_condition_3(tmp_path):
    """With ``train --eval-condition 1 3`` the eval_* columns are condition 1's; the benchmark reads condition 3's."""
    run = _run(tmp_path, [0.2])
    (run / "summary.csv").write_text(
        "timesteps,session_time_s,eval_capture_rate,eval_c1_capture_rate,eval_c3_capture_rate\n"
        "37500,300,0.95,0.95,0.5\n75000,600,1.0,1.0,0.94\n"
    )
    result = _module().time_to_result(run, 0.932)
    assert result["reached"] and result["env_steps"] == 75000 and result["capture_rate"] == 0.94


def test_the_script_trains_each_seed_until_the_target_and_stops_there(tmp_path):
    """The training path, CI-sized: a tiny config, a target of 0 (the first evaluation reaches it)."""
    import json
    import subprocess
    import sys

    import yaml
    from test_run_continuity import ENV_ID, TINY

    config = tmp_path / "tiny.yml"
    config.write_text(yaml.safe_dump({ENV_ID: {**TINY, "n_timesteps": 240}}))
    command = [sys.executable, str(SCRIPT), str(config), "--seeds", "0", "1", "--eval-freq", "80", "--target", "0"]
    out = subprocess.run(
        [*command, "--runs-root", str(tmp_path / "runs")], capture_output=True, text=True, check=True, timeout=600
    ).stdout
    results = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    assert [r["reached"] for r in results] == [True, True] and [r["env_steps"] for r in results] == [80, 80]
    assert "target 0.0% reached in 2 of 2 runs" in out
    for seed in (0, 1):  # each run stopped at its first evaluation, in condition 3
        run = json.loads((tmp_path / "runs" / f"tiny-s{seed}" / "run.json").read_text())
        assert run["eval_conditions"] == [3] and run["sessions"][-1]["stopped_at_capture_rate"] == 80
