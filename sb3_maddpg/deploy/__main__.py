"""``python -m sb3_maddpg.deploy MODEL --fleet fleet.yaml [--simulated]`` (see :mod:`sb3_maddpg.deploy.cli`)."""

import sys

from sb3_maddpg.deploy.cli import main

if __name__ == "__main__":
    sys.exit(main())
