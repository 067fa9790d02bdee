"""``python -m armswing``: the ``armswing`` command (:mod:`armswing.cli`)."""

from armswing.cli import main

raise SystemExit(main())
