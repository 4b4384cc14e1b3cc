"""``python -m planlearn``: the ``planlearn`` command."""

from planlearn.cli.main import main

raise SystemExit(main())
