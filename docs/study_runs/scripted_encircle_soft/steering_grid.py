"""The steering grid behind ``encircle_soft`` (docs/experiments.md, session 16): the scripted encircler with its
full-turn heading error at ``g`` times one step's turn (``g * 0.1 pi`` rad: g = 1 is ``encircle``, g = 6 is
``encircle_soft``), evaluated with the paper's protocol (full-strength evader, the protocol's starts).

Run: python docs/study_runs/scripted_encircle_soft/steering_grid.py all 1,2,3,4,5,6,7,8,16   (conditions 3, 1, 2)
     EP=500 SEED=1000 python docs/study_runs/scripted_encircle_soft/steering_grid.py all 5,6,7
     EVADER=flee python docs/study_runs/scripted_encircle_soft/steering_grid.py 3 1,5,6,7
Environment: EP episodes per row (200), SEED of the starts (0), EVADER (voronoi), N pursuers (3).
"""

import functools
import os
import sys

import numpy as np

from pursuit_evasion import scripted
from sb3_maddpg.application.evaluation import evaluate_conditions, results_markdown
from sb3_maddpg.application.policies import ScriptedPursuerPolicy

names = []
for gain in [float(x) for x in sys.argv[2].split(",")]:
    name = "encircle" if gain == 1 else f"encircle_full_turn_{gain:g}x"
    if gain != 1:
        scripted.SCRIPTED_POLICIES[name] = functools.partial(scripted.encircle, full_turn_error=gain * 0.1 * np.pi)
    names.append(name)
conditions = [3, 1, 2] if sys.argv[1] == "all" else [int(sys.argv[1])]
rows = evaluate_conditions(
    [ScriptedPursuerPolicy(name) for name in names],
    conditions,
    int(os.environ.get("EP", "200")),
    int(os.environ.get("SEED", "0")),
    os.environ.get("EVADER", "voronoi"),
    n_pursuers=int(os.environ.get("N", "3")),
)
print(results_markdown(rows))
