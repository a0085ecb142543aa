"""Shared, session-scoped fixtures: building plants and checkers is the slow part."""

import logging

import numpy as np
import pytest

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.newton_ik import NewtonIk
from rmini_drake.planning.world import CollisionSettings, PlanningWorld
from rmini_drake.robot_description import load_robot_description

logging.getLogger("drake").setLevel(logging.WARNING)


@pytest.fixture(scope="session")
def description():
    return load_robot_description()


@pytest.fixture(scope="session")
def kinematics(description):
    return ArmKinematics.create(description=description)


@pytest.fixture(scope="session")
def ik(kinematics):
    return NewtonIk(kinematics)


@pytest.fixture(scope="session")
def floor_world():
    return PlanningWorld(settings=CollisionSettings(parallelism=False))


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
