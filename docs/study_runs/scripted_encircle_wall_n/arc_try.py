"""Session 19's first try: the wide encircler, its copy (``"circle"``) and the open-arc unevenness (``"arc"``), 200
of the protocol's starts per case (C1-C3, ``flee``, ``area_gradient``, 4-8 pursuers).

Run (from the repository root): NPY_DISABLE_CPU_FEATURES=X86_V4,AVX512_ICL,AVX512_SPR python \
    docs/study_runs/scripted_encircle_wall_n/arc_try.py 200 0
Output: ``arc_try_200_seed0.txt``, made before the library's wide encircler changed its reference gap (session 19),
when "library wide" and "circle" were the same function; "library wide" now gives session 19's figures.
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "scripted_encircle_wall"))
sys.path.insert(0, str(HERE))
from arc_candidates import encircle_wall_arc  # noqa: E402
from harness import evaluate  # noqa: E402

from pursuit_evasion.scripted import encircle_wall_wide  # noqa: E402

CASES = [(1, "voronoi", 3), (2, "voronoi", 3), (3, "voronoi", 3), (3, "flee", 3), (3, "area_gradient", 3)] + [
    (3, "voronoi", n) for n in (4, 5, 6, 7, 8)
]
episodes, seed = int(sys.argv[1]), int(sys.argv[2])
evaluate(encircle_wall_wide, "library wide", CASES, episodes=episodes, seed=seed)
evaluate(lambda p, e, c: encircle_wall_arc(p, e, c, "circle"), "circle (copy)", CASES, episodes=episodes, seed=seed)
evaluate(lambda p, e, c: encircle_wall_arc(p, e, c, "arc"), "arc", CASES, episodes=episodes, seed=seed)
