"""The central claim of the station design: sim and hardware stations export the same ports."""

import dataclasses
import threading

import numpy as np
import pytest
from helpers import REPO
from pydrake.lcm import DrakeLcm

from rmini_drake.hardware.lcm_bridge import encode_status
from rmini_drake.lcm_conventions import RobotMode
from rmini_drake.scenario.loader import load_scenario
from rmini_drake.scenario.schema import HardwareSpec
from rmini_drake.station import make_station

Q_MEASURED = np.array([0.1, 1.2, 2.9, 0.0, 3.0, 0.2])


def _status(utime) -> bytes:
    """What `rmini driver` publishes (its own encoder)."""
    return encode_status(utime=utime, position=Q_MEASURED, velocity=np.zeros(6), position_desired=Q_MEASURED,
                         robot_mode=int(RobotMode.kIdle), robot_utime=utime, success_rate=1.0)


@pytest.fixture(scope="module")
def scenario():
    loaded = load_scenario(REPO / "scenarios" / "seed_dynamic_50.yaml")  # a moving obstacle: a <name>.pose input
    assert loaded.moving_obstacles
    spec = dataclasses.replace(loaded.spec, hardware=HardwareSpec(startup_timeout_s=5.0))
    return dataclasses.replace(loaded, spec=spec)


@pytest.fixture(scope="module")
def hardware_station(scenario):
    """Over memq:// (in-process), with the driver's first status published while the station waits."""
    lcm = DrakeLcm("memq://")
    stop = threading.Event()

    def driver():
        utime = 1
        while not stop.is_set():
            lcm.Publish(scenario.spec.hardware.status_channel, _status(utime))
            utime += 1
            stop.wait(0.01)
    publisher = threading.Thread(target=driver, daemon=True)
    publisher.start()
    try:
        return make_station(scenario, hardware=True, lcm=lcm)
    finally:
        stop.set()
        publisher.join()


@pytest.fixture(scope="module")
def sim_station(scenario):
    return make_station(scenario, hardware=False, initial_position=np.zeros(6))


def _ports(diagram):
    inputs = {diagram.get_input_port(i).get_name(): diagram.get_input_port(i).size()
              for i in range(diagram.num_input_ports())}
    outputs = {diagram.get_output_port(i).get_name(): diagram.get_output_port(i).size()
               for i in range(diagram.num_output_ports())}
    return inputs, outputs


def test_both_stations_export_the_same_input_ports_and_sizes(sim_station, hardware_station):
    assert _ports(sim_station.diagram)[0] == _ports(hardware_station.diagram)[0]


def test_both_stations_export_the_same_output_ports_and_sizes(sim_station, hardware_station):
    assert _ports(sim_station.diagram)[1] == _ports(hardware_station.diagram)[1]


def test_the_exported_ports_are_the_documented_ones(sim_station):
    inputs, outputs = _ports(sim_station.diagram)
    assert set(inputs) == {"r_mini.position", "cylinder.pose"}
    assert set(outputs) == {"r_mini.position_measured", "r_mini.velocity_estimated", "r_mini.fault", "query_object"}


def test_the_hardware_station_starts_from_the_measured_pose(hardware_station):
    assert np.allclose(hardware_station.initial_position, Q_MEASURED)


def test_the_hardware_station_outputs_the_measured_pose_from_the_start(hardware_station):
    context = hardware_station.diagram.CreateDefaultContext()
    measured = hardware_station.diagram.GetOutputPort("r_mini.position_measured").Eval(context)
    assert np.allclose(measured, Q_MEASURED)


def test_the_sim_station_starts_at_its_initial_position(scenario):
    q0 = np.array([0.0, 1.5, 3.0, 0.0, 3.1, 0.0])
    station = make_station(scenario, hardware=False, initial_position=q0)
    context = station.diagram.CreateDefaultContext()
    assert np.allclose(station.diagram.GetOutputPort("r_mini.position_measured").Eval(context), q0)
