"""The parameter tables the node declares, in order: the one list every reader follows.

The node (its ROS parameters), the params-file reader of the tools, the docs generator and
the bag's recorded parameters all take their names from here.
"""

from __future__ import annotations

from skidsteer_sim.model import ModelParameters
from skidsteer_sim.runtime.parameters import NodeParameters

TableTypes = tuple[type[ModelParameters], type[NodeParameters]]
PARAMETER_TABLES: TableTypes = (ModelParameters, NodeParameters)
