"""Evaluate a base variant (and models residual on ``encircle_wall_wide``, with the variant as their base).

Run: NPY_DISABLE_CPU_FEATURES=X86_V4,AVX512_ICL,AVX512_SPR python docs/study_runs/scripted_encircle_wall_n/run.py
     VARIANT EPISODES SEED [MODEL ...]
VARIANT: ``library`` (the library's encircle_wall_wide) or ``mode:reference`` (``arc_candidates.encircle_wall_arc``'s
mode, and the reference gap as a number of pursuers whose even gap it is, or ``none`` for the even gap):
``circle:none`` is session 18's wide encircler, ``circle:3`` session 19's.

Outputs (each line: captured / episodes, mean time to capture, share of captures within 10 m of the wall):
``run_library_seed2000.txt`` (made with session 18's library, so ``circle:none``), ``run_reference3_seed2000.txt``
(the tuning starts), ``run_reference3_seed0.txt`` (the protocol's starts) and ``run_reference3_seed1000.txt`` (fresh
starts), each for the base and the then shipped ``trained_agents/encircle-c3/model.zip`` on it (now
``trained_agents/encircle-c3-wide/model.zip``).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from arc_candidates import encircle_wall_arc  # noqa: E402

from pursuit_evasion import scripted  # noqa: E402
from pursuit_evasion.config import make_config  # noqa: E402
from sb3_maddpg.application.evaluation import run_episodes  # noqa: E402
from sb3_maddpg.application.policies import load_pursuer_policy  # noqa: E402

CASES = [(1, "voronoi", 3), (2, "voronoi", 3), (3, "voronoi", 3), (3, "flee", 3), (3, "area_gradient", 3)] + [
    (3, "voronoi", n) for n in (4, 5, 6, 7, 8)
]

variant, episodes, seed, models = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
if variant != "library":
    mode, ref = variant.split(":")
    reference = None if ref == "none" else 2.0 * np.pi / float(ref)

    def base(p, e, c):
        return encircle_wall_arc(p, e, c, mode, reference=reference)

    scripted.SCRIPTED_POLICIES["encircle_wall_wide"] = base

for name in ["encircle_wall_wide", *models]:
    out = []
    for cond, ev, n in CASES:
        cfg = make_config(cond, n_pursuers=n)
        pol = load_pursuer_policy(name, config=cfg)
        r = run_episodes(pol, cfg, evader=ev, n_episodes=episodes, seed=seed)
        t = r.steps[r.captured].mean() * cfg.dt if r.captured.any() else float("nan")
        wall = (r.wall_distance[r.captured] < 10).mean() * 100 if r.captured.any() else float("nan")
        out.append(f"C{cond}/{ev[:4]}/N{n}: {r.captured.sum()}/{episodes} {t:5.1f}s w{wall:4.1f}")
    print(f"{variant} seed{seed} {Path(name).parent.name or name}:", " | ".join(out), flush=True)
