"""``python -m vicontrol ...``: the ``vicontrol`` command, for an environment whose scripts
folder is not on ``PATH``."""

import sys

from vicontrol._entry import main

sys.exit(main())
