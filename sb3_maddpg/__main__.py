"""``python -m sb3_maddpg``: the ``sb3-maddpg`` command (see :mod:`sb3_maddpg.cli`)."""

import sys

from sb3_maddpg.cli import main

if __name__ == "__main__":
    sys.exit(main())
