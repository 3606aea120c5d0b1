"""Vehicle dynamics (SPEC §2): the ``remus100`` 3-DOF model, the cheap ``nomoto`` model, RK4 stepping.

>>> from auvbench.dynamics import get_model
>>> model = get_model("remus100")
>>> state = model.initial_state()
>>> state = model.step(state, rudder_command_rad=0.2)
>>> state.r > 0  # positive rudder turns to starboard
True
"""

from auvbench.dynamics.models import MODEL_NAMES, VehicleModel, get_model
from auvbench.dynamics.nomoto import NomotoParams
from auvbench.dynamics.remus100 import Remus100Params
from auvbench.dynamics.state import VehicleState, wrap_angle

__all__ = [
    "MODEL_NAMES",
    "NomotoParams",
    "Remus100Params",
    "VehicleModel",
    "VehicleState",
    "get_model",
    "wrap_angle",
]
