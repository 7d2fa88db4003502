"""The time-slaved baseline the paper argues against, as strong as Drake makes it.

* :mod:`~simreg_drake.baseline.schedule`: :class:`FootstepSchedule` (footsteps and step times) and
  :class:`ScheduledGait`, the gait as a function of time;
* :mod:`~simreg_drake.baseline.zmp_preview`: :class:`ZmpPreviewController`, Drake's ``ZmpPlanner``
  and its optimal policy on the measured COM;
* :mod:`~simreg_drake.baseline.controller`: :func:`add_zmp_preview_controller`, wired like the
  simulated regulator.
"""
