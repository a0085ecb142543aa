"""The arm station: one factory for the simulated and the physical arm (as `MakeHardwareStation`).

`make_station(scenario, hardware=...)` returns `StationHandles` whose diagram exports the
same ports either way, so the rest of the diagram cannot tell the two apart:

  input  r_mini.position             commanded joint positions (6)
  output r_mini.position_measured    joint positions (6)
  output r_mini.velocity_estimated   joint velocities (6)
  output r_mini.fault                lcm_conventions.STATION_FAULT_* (0 healthy; sim: always 0)
  output query_object                SceneGraph query object
  input  <obstacle>.pose             FramePoseVector per moving obstacle (illustration)

Each station sets its own initial position: the simulated arm starts at the scenario's
initial target, the physical one wherever its first status says it is
(`StationHandles.initial_position`).
"""

from __future__ import annotations

from rmini_drake.station.handles import StationHandles

__all__ = ["StationHandles", "make_station"]


def make_station(scenario, *, hardware: bool, meshcat=None, initial_position=None, lcm=None) -> StationHandles:
    """The station for a LoadedScenario.

    initial_position: the simulated arm's start joints (the planning problem's initial_q);
      the hardware station ignores it and starts from the measured pose.
    lcm: hardware only; a DrakeLcm to use instead of opening the scenario's lcm_url
      (in-process memq:// tests).
    meshcat: adds a MeshcatVisualizer inside the station (`StationHandles.visualizer`).
    """
    static = list(scenario.static_obstacles)
    moving = [m.placed for m in scenario.moving_obstacles]
    replay_fps = scenario.spec.output.replay_fps
    if hardware:
        from rmini_drake.station.hardware import make_hardware_station

        if scenario.spec.hardware is None:
            from rmini_drake.errors import RminiUserError

            raise RminiUserError(f"{scenario.source}: --hardware needs a 'hardware:' block (lcm_url, channels)")
        handles = make_hardware_station(spec=scenario.spec.hardware, static_obstacles=static,
                                        moving_obstacles=moving, urdf_path=scenario.robot_model, lcm=lcm,
                                        meshcat=meshcat, replay_fps=replay_fps)
        handles.meshcat = meshcat
        return handles
    from rmini_drake.station.sim import make_sim_station

    if initial_position is None:
        raise ValueError("make_station(hardware=False) needs the initial_position (the initial target's joints)")
    handles = make_sim_station(static_obstacles=static, moving_obstacles=moving,
                            time_step=scenario.spec.simulation.time_step_s, urdf_path=scenario.robot_model,
                            initial_position=initial_position, meshcat=meshcat, replay_fps=replay_fps)
    handles.meshcat = meshcat
    return handles
