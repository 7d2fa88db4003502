"""Running a walking Diagram and what comes out of it.

* :mod:`~simreg_drake.sim.diagram`: :class:`WalkingDiagram`, the handle every model factory returns,
  and :func:`add_port_loggers`;
* :mod:`~simreg_drake.sim.run`: :func:`simulate_walking` (the loop, the fall test, pushes, events);
* :mod:`~simreg_drake.sim.results`: :class:`WalkResult`, :class:`ReplayResult`, :class:`FullBodyResult`;
* :mod:`~simreg_drake.sim.outputs`: ``events.csv``, ``trajectory.csv``, ``summary.json``, atomic writes;
* :mod:`~simreg_drake.sim.progress`: progress bars and lines.
"""
