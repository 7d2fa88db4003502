"""Beyond the paper: what mighty's full body needs, each off by default in :class:`~simreg_drake.config.WalkConfig`.

* :mod:`~simreg_drake.extensions.bounded_swing`: speed- and acceleration-bounded foot targets
  (``foot_max_speed_mps``, ``foot_max_accel_mps2``) instead of the paper's filter;
* :mod:`~simreg_drake.extensions.foot_force_control`: foot force difference control in double support
  (``full_body.force_difference_gain_m_per_ns``);
* :mod:`~simreg_drake.extensions.stance_feedback`: the swing target corrected by the stance sole's
  measured offset (``full_body.stance_feedback``);
* :mod:`~simreg_drake.extensions.feedforward`: inverse-dynamics feed-forward torques and the angular
  momentum's ZMP offset (``full_body.feedforward``, ``full_body.momentum_compensation``).

:func:`~simreg_drake.models.mighty_dynamic.mighty_dynamic_walk_config` switches them on.
"""
