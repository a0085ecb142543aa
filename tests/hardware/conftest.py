"""Fixtures for the hardware tests: real processes over a pty and udpm:// LCM on loopback."""

import pytest
from harness import LcmPeer, ProcessGroup, ensure_multicast_route, unique_lcm_url
from host_stalls import PLUGIN_NAME, RERUN_CONDITION, HostStallWatch

RERUNS_AFTER_A_HOST_STALL = 2
RERUN_DELAY_S = 5.0  # a disturbance of the host tends to last a while


def pytest_collection_modifyitems(config, items):
    """Tests that start real processes may be re-run, but only after a host stall (host_stalls.py)."""
    timed = [item for item in items if "procs" in getattr(item, "fixturenames", ())]
    if not timed or config.pluginmanager.getplugin(PLUGIN_NAME) is not None:
        return
    config.pluginmanager.register(HostStallWatch(), PLUGIN_NAME)
    for item in timed:
        item.add_marker(pytest.mark.flaky(reruns=RERUNS_AFTER_A_HOST_STALL, reruns_delay=RERUN_DELAY_S,
                                          condition=RERUN_CONDITION))


def pytest_unconfigure(config):
    watch = config.pluginmanager.getplugin(PLUGIN_NAME)
    if watch is not None:
        watch.stop()


@pytest.fixture(scope="session")
def multicast():
    ok, reason = ensure_multicast_route()
    if not ok:
        pytest.skip(reason)


@pytest.fixture
def procs():
    with ProcessGroup() as group:
        yield group


@pytest.fixture
def lcm_url(multicast):
    return unique_lcm_url()


class Rig:
    """An emulated arm, a driver on its pty, and an in-process LCM peer; all cleaned up by `procs`."""

    def __init__(self, procs, lcm_url, emulator_args=(), driver_args=()):
        self.url = lcm_url
        self.emulator = procs.emulator(*emulator_args)
        self.peer = LcmPeer(lcm_url)
        self.driver = procs.driver(self.emulator.path, lcm_url, *driver_args)
        first = self.peer.wait_for_status(timeout=20.0)
        assert first is not None, f"no status from the driver: {self.driver.stderr[-5:]}"
        self.q0 = list(first.joint_position)


@pytest.fixture
def make_rig(procs, lcm_url):
    def make(emulator_args=(), driver_args=()):
        return Rig(procs, lcm_url, emulator_args, driver_args)
    return make
