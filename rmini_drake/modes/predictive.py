"""The predictive mode: obstacles known only through a sensor; legs planned in space and time.

  obstacle true state --> ObstacleSensor (perception: rate, noise, latency, dropout)
      --measurements--> ObstacleEstimator --prediction--> PredictiveCyclePlanner
      --command_trajectory--> CommandFollower --> station r_mini.position

The wiring is the guarantee that the planner knows obstacles only through measurements:
the true obstacle states are connected to the ObstacleSensor and to nothing else of this
mode (the collision monitor, which scores the run, sees them too). On the hardware path a
tracker may deliver the measurements instead (`measurements_port`, `perception.source: lcm`:
LcmObstacleMeasurements, wired by the diagram builder), and the estimator and planner cannot
tell the difference; its `tracker_ok` (`perception_ok_port`) holds the planner while stale.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rmini_drake.modes import PlanningHandles
from rmini_drake.modes.paper import cycle_targets
from rmini_drake.planning.motion_planner import MotionPlanner
from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.predictive.estimator import REGION_POINTS, EstimatorSpec, ObstacleEstimator
from rmini_drake.predictive.ghosts import PredictionGhosts
from rmini_drake.predictive.planner import PredictiveCyclePlanner, PredictiveSettings
from rmini_drake.predictive.reactions import refuge_candidates
from rmini_drake.predictive.sensor import ObstacleSensor, SensorSpec
from rmini_drake.predictive.spacetime import SpaceTimeChecker
from rmini_drake.systems.command_follower import CommandFollower
from rmini_drake.systems.cycle_space_planner import LegPlanner

PLAN_TIME_LIMIT_S = 0.5
REGION_MARGIN_M = 0.03  # routes around an obstacle's sweep keep this from its ghosts


def sensor_spec(spec) -> SensorSpec:
    p = spec.perception
    return SensorSpec(rate_hz=p.rate_hz, noise_std_m=p.noise_std_m, latency_s=p.latency_s, dropout=p.dropout)


def estimator_spec(spec) -> EstimatorSpec:
    p = spec.predictive
    return EstimatorSpec(noise_std_m=spec.perception.noise_std_m, min_speed_bound_mps=p.min_speed_bound_mps,
                         min_accel_bound_mps2=p.min_accel_bound_mps2, confidence=p.confidence,
                         periodic=p.learn_periodic, max_speed_mps=p.max_obstacle_speed_mps)


def predictive_settings(spec) -> PredictiveSettings:
    p = spec.predictive
    return PredictiveSettings(recheck_period_s=1.0 / p.recheck_rate_hz, hold_horizon_s=p.hold_horizon_s,
                              park_through_period=p.park_through_period,
                              visit_between_passes=p.visit_between_passes,
                              exit_to_refuge=p.exit_to_refuge,
                              wait_out_of_sweeps=p.wait_out_of_sweeps,
                              max_wait_s=p.max_wait_s, accept_margin_m=p.accept_margin_m,
                              accept_taper_m=p.accept_taper_m,
                              react_margin_m=p.react_margin_m, retry_delay_s=spec.planning.retry_delay_s,
                              max_tracking_error_rad=p.max_tracking_error_rad)


def region_planner(scenario, settings) -> MotionPlanner:
    """A MotionPlanner on a world holding REGION_POINTS ghosts (the obstacle's own shape) per
    moving obstacle, placed where it has been lately: routes around its whole sweep."""
    ghosts = [PlacedObstacle(f"{m.name}_ghost{k}", m.shape) for m in scenario.moving_obstacles
              for k in range(REGION_POINTS)]
    world = PlanningWorld(list(scenario.static_obstacles), ghosts, settings=CollisionSettings(margin=REGION_MARGIN_M),
                          urdf_path=scenario.robot_model)
    # Planned once per sweep and start (then cached): worth rope shortcuts.
    planner = MotionPlanner(world, dataclasses.replace(settings, rope_shortcuts=True, simplify=True))
    planner.ghosts_per_obstacle = REGION_POINTS
    return planner


def make_predictive_leg_planner(scenario, problem) -> LegPlanner:
    spec = scenario.spec
    kinematics = problem.ik.kinematics
    description = kinematics.description
    # A leg is planned inside a 20 ms tick and its wall time is charged (latency: measured):
    # a planner that cannot find a leg soon is better stopped and asked again later.
    settings = scenario.planner_settings(name=spec.predictive.planner or None,
                                         time_limit_s=min(spec.planner.time_limit_s, PLAN_TIME_LIMIT_S))
    return LegPlanner(MotionPlanner(problem.world, settings, problem.ik), kinematics.plant,
                      description.velocity_limits * spec.speed_scaling,
                      description.acceleration_limits * spec.speed_scaling)


class PredictiveMode:
    name = "predictive"

    def add_to_builder(self, builder, *, scenario, problem, station, obstacles: dict, command_input,
                       position_measured, initial_position, first_target: int, start_path=None,
                       meshcat=None, measurements_port=None, perception_ok_port=None) -> PlanningHandles:
        """`measurements_port`: a MeasurementSet output to use instead of a sensor of the true
        obstacle states (an external tracker); `perception_ok_port`: a 1-vector, 0 while that
        tracker is stale or absent, wired to the planner's `perception_ok` (no leg starts)."""
        spec = scenario.spec
        names = list(obstacles)
        if measurements_port is None:
            sensor = builder.AddSystem(ObstacleSensor(names, sensor_spec(spec), seed=spec.planner.seed))
            for name, system in obstacles.items():
                builder.Connect(system.GetOutputPort("state"), sensor.GetInputPort(f"{name}.state"))
            measurements_port = sensor.GetOutputPort("measurements")
        settings = predictive_settings(spec)
        estimator = builder.AddSystem(ObstacleEstimator(len(names), estimator_spec(spec),
                                                        period_s=settings.recheck_period_s))
        builder.Connect(measurements_port, estimator.GetInputPort("measurements"))
        leg_planner = make_predictive_leg_planner(scenario, problem)
        description = problem.ik.kinematics.description
        named = [problem.start_q, problem.goal_q, description.configurations["home"]]
        refuges = refuge_candidates(problem.world, description.lower_limits, description.upper_limits, named,
                                    count=settings.refuge_count, seed=spec.planner.seed)
        planning = spec.planning
        planner = builder.AddSystem(PredictiveCyclePlanner(
            leg_planner=leg_planner, checker=SpaceTimeChecker(problem.world), targets=cycle_targets(scenario),
            q_initial=np.asarray(initial_position), obstacle_count=len(names),
            full_velocity_limit=description.velocity_limits * spec.predictive.reaction_speed_scaling,
            full_acceleration_limit=description.acceleration_limits,
            refuges=refuges, latency_model=planning.latency, fixed_latency_s=planning.fixed_latency_s,
            settings=settings, first_target=first_target, start_path=start_path,
            region_planner=region_planner(scenario, leg_planner.planner.settings) if names else None))
        builder.Connect(estimator.GetOutputPort("prediction"), planner.GetInputPort("obstacle_prediction"))
        if meshcat is not None and names:
            ghosts = builder.AddSystem(PredictionGhosts(meshcat, scenario.moving_obstacles,
                                                        period_s=1.0 / spec.output.replay_fps))
            builder.Connect(estimator.GetOutputPort("prediction"), ghosts.GetInputPort("obstacle_prediction"))
        builder.Connect(position_measured, planner.GetInputPort("position_measured"))
        if perception_ok_port is not None:
            builder.Connect(perception_ok_port, planner.GetInputPort("perception_ok"))
        follower = builder.AddSystem(CommandFollower())
        builder.Connect(planner.GetOutputPort("command_trajectory"), follower.get_input_port())
        builder.Connect(follower.get_output_port(), command_input)
        return PlanningHandles(planner=planner, command=follower.get_output_port(),
                               cycle_status=planner.GetOutputPort("cycle_status"))
