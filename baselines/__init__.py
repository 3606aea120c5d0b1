"""Reference baselines of SPEC §8: ET-PPO, ET-SAC, ET-SAC-PER and ET-SAC-ERE on Stable-Baselines3.

Not part of the auvbench library (the wheel installs ``auvbench`` only): the baselines run from a checkout of
the repository, from its root: ``python -m baselines.train`` trains one run and ``python -m baselines.sweep``
runs the paper protocol (methods × scenarios × seeds). They need the ``train`` extra; run as a command
(``python -m baselines.<tool>``) without it, the package exits with one line naming the install command
instead of a traceback of the first missing import.
"""

import sys

from auvbench.extras import require_extra

# runpy sets sys.argv[0] to "-m" while it imports the package of the module it is about to run
require_extra("train", "python -m baselines", exit_on_missing=sys.argv[:1] == ["-m"])
