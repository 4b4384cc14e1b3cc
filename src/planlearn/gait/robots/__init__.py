"""The robots a gait is learned on: a robot as data (``spec``, read from its TOML description), the registry of
built-in robots (``registry``), the description checked against its MJCF and domain (``binding``), the simulated
robot (``robot``, ``readings``, ``servos``, ``realism``) and the control surface a plan drives (``interface``)."""
