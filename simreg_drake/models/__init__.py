"""One Diagram factory per model, and the one registry of models and controllers.

* :mod:`~simreg_drake.models.controller`: :func:`add_walking_controller`, the Fig. 8 controller wired
  to any plant's ports;
* :mod:`~simreg_drake.models.pendulum`: the paper's pendulum walk (and the baseline on it), :func:`run_walk`;
* :mod:`~simreg_drake.models.mighty_replay`: the walk replayed on mighty by IK (Fig. 13), its preset;
* :mod:`~simreg_drake.models.mighty_dynamic`: mighty in full dynamics, its preset;
* :mod:`~simreg_drake.models.registry`: :data:`MODELS` (name -> preset, builder, runner, durations)
  and :data:`CONTROLLERS`.
"""
