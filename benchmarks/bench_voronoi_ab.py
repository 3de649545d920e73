"""A/B of the evader's Voronoi cell: this tree's ``voronoi_centroid`` against the one of another git revision,
timed in the same process, interleaved round by round (load from other processes hits both alike).

    python benchmarks/bench_voronoi_ab.py --against a284b8c~1      # before the coincident-sites fix
    python benchmarks/bench_voronoi_ab.py --quick                  # CI-sized

Prints, per batch size B, the best-of-rounds microseconds per call of each and their ratio (this tree / the
revision). The states are uniform random (evader and 3 pursuers over the disc, K = 64 boundary sites).
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pursuit_evasion.geometry as current

ROOT = Path(__file__).resolve().parents[1]


def load_revision(revision: str):
    """``pursuit_evasion/geometry.py`` as it was at ``revision``, imported as a separate module."""
    source = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{revision}:envs/pursuit_evasion/geometry.py"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    path = Path(tempfile.mkdtemp()) / "geometry_at_revision.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("geometry_at_revision", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--against", default="HEAD", help="git revision to compare with (default HEAD)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--calls", type=int, default=20000, help="arena-evaluations per timed window")
    parser.add_argument("--quick", action="store_true", help="CI-sized: B = 1 and 8, 2 rounds, few calls")
    args = parser.parse_args()
    if args.quick:
        args.sizes, args.rounds, args.calls = [1, 8], 2, 64
    other = load_revision(args.against)
    rng = np.random.default_rng(0)
    print(f"| B | this tree (us/call) | {args.against} (us/call) | ratio |")
    print("|---|---|---|---|")
    for batch in args.sizes:
        radius = 69.9 * np.sqrt(rng.random((batch, 4)))
        theta = rng.uniform(-np.pi, np.pi, (batch, 4))
        points = np.stack([radius * np.cos(theta), radius * np.sin(theta)], axis=-1)
        evader, pursuers = points[:, 0].copy(), points[:, 1:].copy()
        n = max(2, args.calls // batch)
        best = {"new": np.inf, "old": np.inf}
        for _ in range(args.rounds):
            for name, module in (("new", current), ("old", other)):
                start = time.perf_counter()
                for _ in range(n):
                    module.voronoi_centroid(evader, pursuers, 70.0, 64)
                best[name] = min(best[name], (time.perf_counter() - start) / n)
        print(f"| {batch} | {best['new'] * 1e6:.1f} | {best['old'] * 1e6:.1f} | {best['new'] / best['old']:.2f} |")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
