"""Learning the plan's parameters by trial and error (paper §5–6): the plan as a controller, the hill climber and
the other learners, one attempt and the experiment of many, their result files, the learners compared, and how
much the planner does."""
