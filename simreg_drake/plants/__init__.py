"""What the controller drives: the paper's pendulum, the robot mighty, its full-body plant and sensors, pushes.

* :mod:`~simreg_drake.plants.pendulum`: :class:`InvertedPendulumPlant`, eq. (1)-(2) (section IV);
* :mod:`~simreg_drake.plants.mighty`: mighty's URDF, loading, standing pose, sole sizes, task Jacobians;
* :mod:`~simreg_drake.plants.full_body`: mighty's MultibodyPlant with ground contact and PD servos;
* :mod:`~simreg_drake.plants.com_estimator`, :mod:`~simreg_drake.plants.contact_zmp`: its measured COM and ZMP;
* :mod:`~simreg_drake.plants.push`: :class:`PushForce`, :class:`PushSpatialForce`.
"""
