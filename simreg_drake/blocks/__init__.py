"""The blocks of the paper's Fig. 8, one Drake system a module.

* :mod:`~simreg_drake.blocks.simulated_regulator`: :class:`SimulatedRegulator`, eq. (4)-(5);
* :mod:`~simreg_drake.blocks.zmp_saturator`: :class:`ZmpSaturator`, Fig. 3;
* :mod:`~simreg_drake.blocks.foot_planner`: :class:`FootPlanner`, eq. (6)-(8);
* :mod:`~simreg_drake.blocks.swing_foot`: :class:`SwingFootTrajectory`, eq. (9)-(10);
* :mod:`~simreg_drake.blocks.low_pass_filter`: :class:`FootTargetFilter`, 1 / (0.02 s + 1)^2;
* :mod:`~simreg_drake.blocks.gait_transition`: :class:`GaitTransition`, section III and eq. (11);
* :mod:`~simreg_drake.blocks.ip_observer`: :class:`IpObserver`, the desired COM (ref. [18]);
* :mod:`~simreg_drake.blocks.ik_observer`: :class:`IkObserver`, the motion rate resolver (mighty).

Each takes explicit arguments (the model factories of :mod:`simreg_drake.models`
pass them from a validated :class:`~simreg_drake.config.WalkConfig`).
"""
