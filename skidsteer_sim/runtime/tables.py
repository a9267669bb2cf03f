"""The parameter tables the node declares, in order: the one list every reader follows.

The node (its ROS parameters), the params-file reader of the tools, the docs generator and
the bag's recorded parameters all take their names from here, and every reader checks the
rules between the tables with :func:`check_together`.
"""

from __future__ import annotations

from skidsteer_sim.model import ModelParameters
from skidsteer_sim.parameter_spec import ParameterError
from skidsteer_sim.runtime.parameters import NodeParameters

TableTypes = tuple[type[ModelParameters], type[NodeParameters]]
PARAMETER_TABLES: TableTypes = (ModelParameters, NodeParameters)


def check_together(model_params: ModelParameters, node_params: NodeParameters) -> None:
    """The rules between the tables: one wheel joint name per wheel of the model."""
    names, wheels = node_params.wheel_joint_names, model_params.wheel_count
    if len(names) != wheels:
        raise ParameterError(
            f"parameter 'wheel_joint_names' has {len(names)} names but axle_count = "
            f"{model_params.axle_count} makes {wheels} wheels: give one name per wheel, the "
            "left side front to back, then the right"
        )
