"""The predictive planning mode: the arm keeps cycling while obstacles move, without contact.

Only this path carries obstacle knowledge to the predictive planner (DESIGN §1):

  obstacle true state --> ObstacleSensor (rate, noise, latency, dropout) --measurements-->
  ObstacleEstimator (Kalman filter + periodic model learnt online) --prediction-->
  PredictiveCyclePlanner (space-time legs; re-check at >= 50 Hz; brake, replan, stop, retreat)

Modules: `measurements` (the data that crosses the sensor port), `sensor` (the synthetic
sensor system), `estimator` (filters and the estimator system), `prediction` (predicted
occupancy: centre and uncertainty radius as functions of time), `spacetime` (checks of
timed joint trajectories against a prediction with Drake distance queries), `reactions`
(braking and refuge poses), `planner` (the planner system).
"""
