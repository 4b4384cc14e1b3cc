"""Planning and bounds (paper §4.1–4.2): the domain file checked by reasoning (``domains``), the solvers (z3,
HiGHS), the loop-finding planner, the plan's constraints and their bounds, and the learner's parameter spaces."""
