"""Loading r_mini into a MultibodyPlant.

`add_r_mini(plant)` is used by every diagram (planning world, simulation station);
`ArmKinematics` is a finalised, arm-only plant for kinematics and IK.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, ModelInstanceIndex

from rmini_drake.errors import RminiUserError
from rmini_drake.paths import ROBOT_URDF
from rmini_drake.robot_description import RobotDescription, load_robot_description

BASE_LINK = "r_mini_base"


def _without_collision_geometry(urdf_text: str) -> str:
    root = ElementTree.fromstring(urdf_text)
    for link in root.iter("link"):
        for collision in link.findall("collision"):
            link.remove(collision)
    return ElementTree.tostring(root, encoding="unicode")


def add_r_mini(plant: MultibodyPlant, urdf_path: Path | str = ROBOT_URDF,
               base_pose: RigidTransform | None = None, collision_geometry: bool = True) -> ModelInstanceIndex:
    """Adds r_mini to an unfinalised plant, base welded to the world; returns its instance.

    collision_geometry=False loads the visual model only: a simulated arm that needs no
    contact then costs the plant no geometry queries per step.
    """
    urdf_path = Path(urdf_path)
    if not urdf_path.is_file():
        raise RminiUserError(f"{urdf_path}: robot model file not found")
    if collision_geometry:
        (instance,) = Parser(plant).AddModels(str(urdf_path))
    else:
        (instance,) = Parser(plant).AddModelsFromString(_without_collision_geometry(urdf_path.read_text()), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(BASE_LINK, instance),
                     base_pose if base_pose is not None else RigidTransform())
    return instance


@dataclass
class ArmKinematics:
    """A finalised plant holding only r_mini, with one context for kinematics queries.

    Not thread-safe (one context); make one per thread.
    """

    description: RobotDescription
    plant: MultibodyPlant
    instance: ModelInstanceIndex

    @classmethod
    def create(cls, urdf_path: Path | str = ROBOT_URDF,
               description: RobotDescription | None = None) -> ArmKinematics:
        plant = MultibodyPlant(time_step=0.0)
        instance = add_r_mini(plant, urdf_path)
        plant.Finalize()
        kinematics = cls(description or load_robot_description(), plant, instance)
        kinematics._setup()
        return kinematics

    def _setup(self):
        self.context = self.plant.CreateDefaultContext()
        self.tool_frame = self.plant.GetFrameByName(self.description.tool_frame, self.instance)
        self.world_frame = self.plant.world_frame()
        self.lower = self.plant.GetPositionLowerLimits()
        self.upper = self.plant.GetPositionUpperLimits()
        assert self.plant.num_positions() == 6, "r_mini must have exactly six joints"

    def tool_pose(self, q) -> RigidTransform:
        self.plant.SetPositions(self.context, np.asarray(q, dtype=float))
        return self.tool_frame.CalcPoseInWorld(self.context)

    def tool_jacobian(self, q) -> np.ndarray:
        """6x6 spatial Jacobian [angular; translational] of the tool frame origin in world."""
        self.plant.SetPositions(self.context, np.asarray(q, dtype=float))
        return self.jacobian_at_current()

    def jacobian_at_current(self) -> np.ndarray:
        return self.plant.CalcJacobianSpatialVelocity(
            self.context, JacobianWrtVariable.kQDot, self.tool_frame, np.zeros(3),
            self.world_frame, self.world_frame)

    def set_positions_and_get_tool_pose_matrix(self, q: np.ndarray) -> np.ndarray:
        """4x4 tool pose at q, leaving q in the context for `jacobian_at_current` (IK hot path)."""
        self.plant.SetPositions(self.context, q)
        return self.tool_frame.CalcPoseInWorld(self.context).GetAsMatrix4()
