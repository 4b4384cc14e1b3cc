"""``make bench``: the longer measurements, each a Markdown section naming the command that reproduces it.

``python -m planlearn.bench [--only a,b] [--out docs/notes/benchmarks.md]`` runs the sections of
:data:`planlearn.bench.registry.SECTIONS`. Speed figures are ratios measured within one run (the machine is shared
and noisy), never timed tests.
"""
