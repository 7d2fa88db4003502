"""What a user sees: the Fig. 12 markers in Meshcat, the Fig. 10/11 plots, recordings, Diagram pictures.

* :mod:`~simreg_drake.viz.markers`: :class:`WalkMarkers`, :class:`PushArrow` (Meshcat, recordable);
* :mod:`~simreg_drake.viz.figures`: Fig. 10 / 11 and the push-recovery frontier (matplotlib);
* :mod:`~simreg_drake.viz.recording`: a quiet Meshcat, the camera, recording, ``recording.html``;
* :mod:`~simreg_drake.viz.graphviz`: the Diagram pictures of ``diagrams/``.
"""
