"""``python -m planlearn``: the ``planlearn`` command."""

from planlearn.cli.main import command

raise SystemExit(command())
