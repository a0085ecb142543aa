"""PredictionGhosts: the estimator's predicted obstacles drawn in meshcat, translucent, beside the true ones.

Each ghost is the obstacle's own shape at the centre the prediction gives for the current
time (the latest measurement carried forward over its latency), so the replay shows what
the planner believed. Poses are written with `time_in_recording`, so replay.html animates
them with the rest of the scene.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Rgba
from pydrake.math import RigidTransform
from pydrake.systems.framework import EventStatus, LeafSystem

from rmini_drake.predictive.prediction import ScenePrediction

GHOST_RGBA = Rgba(0.2, 0.6, 1.0, 0.3)


class PredictionGhosts(LeafSystem):
    """Draws each obstacle's predicted position in meshcat (`/predicted/<name>`).

    .. pydrake_system::

        name: prediction_ghosts
        input_ports:
        - obstacle_prediction  (abstract ScenePrediction)

    No outputs, no state: a periodic publish at `period_s` sets each ghost's pose and
    visibility (hidden until the obstacle has been measured).
    """

    def __init__(self, meshcat, obstacles, *, period_s: float, recording: bool = True):
        super().__init__()
        self.set_name("prediction_ghosts")
        self._meshcat = meshcat
        self._names = [o.name for o in obstacles]
        self._recording = recording
        self._prediction = self.DeclareAbstractInputPort(
            "obstacle_prediction", AbstractValue.Make(ScenePrediction.nothing_seen(len(self._names))))
        for obstacle in obstacles:
            meshcat.SetObject(self._path(obstacle.name), obstacle.shape.to_drake(), GHOST_RGBA)
            meshcat.SetProperty(self._path(obstacle.name), "visible", False)
        self.DeclarePeriodicPublishEvent(period_s, 0.0, self._publish)

    @staticmethod
    def _path(name: str) -> str:
        return f"/predicted/{name}"

    def _publish(self, context):
        t = context.get_time()
        centres, _ = self._prediction.Eval(context).at([t])
        when = t if self._recording else None
        for name, centre in zip(self._names, centres[0]):
            path = self._path(name)
            self._meshcat.SetProperty(path, "visible", centre is not None, when)
            if centre is not None:
                self._meshcat.SetTransform(path, RigidTransform(np.asarray(centre)), when)
        return EventStatus.Succeeded()
