"""The paper's mode (Algorithm 3): a snapshot of the true obstacles at each leg start.

Its CycleSpacePlanner reads the obstacles' true states; nothing is re-checked while a leg
runs. A CommandFollower turns the committed command trajectory into the station's
position command.
"""

from __future__ import annotations

import numpy as np

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.modes import PlanningHandles
from rmini_drake.planning.motion_planner import MotionPlanner
from rmini_drake.systems.command_follower import CommandFollower
from rmini_drake.systems.cycle_space_planner import CycleSpacePlanner, LegPlanner


def cycle_targets(scenario) -> list:
    """initial, intermediates, goal, intermediates reversed: the cycle's legs end at these."""
    def goal_of(target):
        return list(target.pose) if target.pose else np.array(target.joints)
    spec = scenario.spec
    middle = [goal_of(t) for t in spec.intermediate]
    return [goal_of(spec.initial), *middle, goal_of(spec.goal), *reversed(middle)]


def make_leg_planner(scenario, problem) -> LegPlanner:
    """The scenario's planner on the problem's world, timed at the scenario's speed scaling."""
    kinematics: ArmKinematics = problem.ik.kinematics
    description = kinematics.description
    scaling = scenario.spec.speed_scaling
    motion_planner = MotionPlanner(problem.world, scenario.planner_settings(), problem.ik)
    return LegPlanner(motion_planner, kinematics.plant, description.velocity_limits * scaling,
                      description.acceleration_limits * scaling)


class PaperMode:
    name = "paper"

    def add_to_builder(self, builder, *, scenario, problem, station, obstacles: dict, command_input,
                       position_measured, initial_position, first_target: int, start_path=None,
                       meshcat=None) -> PlanningHandles:
        spec = scenario.spec
        planning = spec.planning
        planner = builder.AddSystem(CycleSpacePlanner(
            leg_planner=make_leg_planner(scenario, problem), targets=cycle_targets(scenario),
            q_initial=initial_position, obstacle_names=list(obstacles), latency_model=planning.latency,
            fixed_latency_s=planning.fixed_latency_s, retry_delay_s=planning.retry_delay_s,
            period_s=spec.simulation.planner_period_s, first_target=first_target, start_path=start_path))
        follower = builder.AddSystem(CommandFollower())
        builder.Connect(planner.GetOutputPort("command_trajectory"), follower.get_input_port())
        builder.Connect(follower.get_output_port(), command_input)
        builder.Connect(position_measured, planner.GetInputPort("position_measured"))
        for name, system in obstacles.items():
            builder.Connect(system.GetOutputPort("state"), planner.GetInputPort(f"{name}.state"))
        return PlanningHandles(planner=planner, command=follower.get_output_port(),
                               cycle_status=planner.GetOutputPort("cycle_status"))
