"""``python -m planlearn.bench``: the benchmark command line (it lives in :mod:`planlearn.cli.bench`)."""

from planlearn.cli.bench import main

raise SystemExit(main())
