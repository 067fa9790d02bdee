"""``python -m armswing.cli``: the ``armswing`` command."""

import sys

from armswing.cli import main

sys.exit(main())
