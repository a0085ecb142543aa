import numpy as np

from rmini_drake.paths import ROBOT_URDF
from rmini_drake.urdf_generator import generate_urdf, link_inertia


def test_committed_urdf_matches_the_generator(description):
    assert ROBOT_URDF.read_text() == generate_urdf(description), (
        "rmini_drake/models/r_mini.urdf is out of date: run `rmini model generate`")


def test_generator_is_deterministic(description):
    assert generate_urdf(description) == generate_urdf(description)


def test_link_inertias_are_physically_valid(description):
    for link in description.links:
        _, inertia = link_inertia(link)
        eigenvalues = np.linalg.eigvalsh(inertia)
        assert (eigenvalues > 0).all(), link.name
        # Triangle inequality of principal moments holds for any real body.
        a, b, c = sorted(eigenvalues)
        assert a + b >= c * (1 - 1e-9), link.name


def test_plant_masses_come_from_the_description(kinematics, description):
    plant = kinematics.plant
    for link in description.links:
        body = plant.GetBodyByName(link.name, kinematics.instance)
        assert body.default_mass() == link.mass
