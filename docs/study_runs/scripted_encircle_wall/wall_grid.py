"""The grid behind ``encircle_wall`` and ``encircle_wall_wide`` (docs/experiments.md, session 18): the wide ring
radius (4 / 6 / 8 evader turning radii), the full-turn heading error (0.5 / 0.6 / 0.7 pi) and a margin inside the wall
(0 / 5 m), 200 of the protocol's starts per case; ``grid_200_seed0.txt`` is its output.

Run: NPY_DISABLE_CPU_FEATURES=X86_V4,AVX512_ICL,AVX512_SPR python docs/study_runs/scripted_encircle_wall/wall_grid.py
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from candidates import encircle_wall  # noqa: E402
from harness import CASES, evaluate  # noqa: E402

for factor in [4.0, 6.0, 8.0]:
    for turn in [0.5, 0.6, 0.7]:
        for margin in [0.0, 5.0]:

            def policy(pursuers, evader, config, factor=factor, turn=turn, margin=margin):
                radius = factor * config.evader_speed / config.evader_max_turn_rate
                return encircle_wall(
                    pursuers, evader, config, wide_radius=radius, full_turn_error=turn * np.pi, margin=margin
                )

            evaluate(policy, f"wf{factor} g{turn} m{margin}", CASES, episodes=200)
