"""Regenerate ``maddpg_golden_v1.zip`` and its expected outputs (only when the format version changes).

Run from the repository root: ``python tests/data/make_golden_maddpg.py``. The test
``tests/test_maddpg_sb3.py::test_golden_zip_still_loads`` loads the committed zip; a change that makes it fail
breaks every model users have saved, so bump ``MADDPG_FORMAT_VERSION`` and write a ``_v2`` file instead of
overwriting this one.
"""

import json
from pathlib import Path

import numpy as np

from sb3_maddpg import MADDPG
from sb3_maddpg.common.envs import MultiAgentNavigationEnv

HERE = Path(__file__).parent


def main() -> None:
    env = MultiAgentNavigationEnv(n_agents=3, action_low=-0.5, action_high=np.array([1, 1, 2, 2, 3, 3]))
    model = MADDPG(
        "MlpPolicy",
        env,
        buffer_size=500,
        learning_starts=50,
        batch_size=16,
        seed=7,
        policy_kwargs={"net_arch": {"pi": [8], "qf": [8, 4]}},
    )
    model.learn(100)
    model.save(HERE / "maddpg_golden_v1.zip")
    obs = env.reset(seed=11)[0]
    expected = {
        "observation": obs.tolist(),
        "action": model.predict(obs)[0].tolist(),
        "state_dict_keys": sorted(model.policy.state_dict()),
    }
    (HERE / "maddpg_golden_v1.json").write_text(json.dumps(expected, indent=1) + "\n")


if __name__ == "__main__":
    main()
