"""``python -m pipelines`` is the ``talos-wbc`` command."""

from pipelines.cli import main

raise SystemExit(main())
