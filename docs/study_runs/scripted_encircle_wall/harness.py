"""Session 18's quick harness for scripted encircler candidates (docs/experiments.md): capture rate, mean time to
capture and the share of captures within 10 m of the wall, per (condition, evader, N), on the protocol's starts.

Run: NPY_DISABLE_CPU_FEATURES=X86_V4,AVX512_ICL,AVX512_SPR python docs/study_runs/scripted_encircle_wall/wall_grid.py
"""

import numpy as np

from pursuit_evasion.config import make_config
from sb3_maddpg.application.evaluation import run_episodes
from sb3_maddpg.application.policies import ScriptedPursuerPolicy


def evaluate(fn, label, cases, episodes=100, seed=0):
    """One line per candidate: each case's capture rate, mean time and near-wall share."""
    pol = ScriptedPursuerPolicy("encircle")
    pol._fn = fn
    out = []
    for cond, ev, n in cases:
        cfg = make_config(cond, n_pursuers=n)
        r = run_episodes(pol, cfg, evader=ev, n_episodes=episodes, seed=seed)
        cap = r.captured.mean() * 100
        t = (r.steps[r.captured].mean() * cfg.dt) if r.captured.any() else float("nan")
        wall = (r.wall_distance[r.captured] < 10).mean() * 100 if r.captured.any() else float("nan")
        out.append(f"C{cond}/{ev[:4]}/N{n}: {cap:5.1f}% {t:5.1f}s w{wall:4.1f}")
    print(label.ljust(22), " | ".join(out), flush=True)


CASES = [
    (1, "voronoi", 3),
    (2, "voronoi", 3),
    (3, "voronoi", 3),
    (3, "flee", 3),
    (3, "area_gradient", 3),
    (3, "voronoi", 4),
    (3, "voronoi", 5),
    (3, "voronoi", 6),
    (3, "voronoi", 8),
]


def failures(fn, cond, ev, n, episodes=100, seed=0, show=3):
    """The episodes ``fn`` does not capture, and the bearings and distances of a few of them over time."""
    pol = ScriptedPursuerPolicy("encircle")
    pol._fn = fn
    cfg = make_config(cond, n_pursuers=n)
    r = run_episodes(pol, cfg, evader=ev, n_episodes=episodes, seed=seed, record=True)
    bad = np.flatnonzero(~r.captured)
    print("failures", bad)
    for k in bad[:show]:
        log = r.logs[k]
        P = log["pursuer_poses"] if isinstance(log, dict) else log.pursuer_poses
        E = log["evader_pose"] if isinstance(log, dict) else log.evader_pose
        for t in [1000, 1500, 2000, 2400]:
            e = E[t, :2]
            p = P[t, :, :2]
            ang = np.sort(np.degrees(np.arctan2(*(p - e)[:, ::-1].T)) % 360)
            gaps = np.diff(np.r_[ang, ang[0] + 360])
            distances = np.round(np.linalg.norm(p - e, axis=1), 1)
            radii = np.round(np.linalg.norm(p, axis=1), 1)
            moved = np.linalg.norm(E[t, :2] - E[t - 50, :2])
            print(f"  ep{k} t={t} d={distances} |p|={radii} gaps={gaps.round().astype(int)}")
            print(f"    evader moved {moved:.0f} m in the last 50 steps")
