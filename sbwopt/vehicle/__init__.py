"""The demand side's vehicle: parameters, the reference bicycle model and its options.

- :mod:`~sbwopt.vehicle.params`: :class:`VehicleParams` (thesis Table 2 defaults) and
  :func:`load_vehicle` for vehicle YAML files.
- :mod:`~sbwopt.vehicle.bicycle`: state space, modes, steady state and the exact
  open-loop simulation :func:`simulate_open_loop`.
- :mod:`~sbwopt.vehicle.steering`: the handwheel torque of thesis eq. 11.
- :mod:`~sbwopt.vehicle.assist`: the hydraulic power-assist option.
- :mod:`~sbwopt.vehicle.friction`: the steering friction option (Dahl hysteresis).
"""

from .assist import HydraulicAssist
from .bicycle import (
    BicycleResponse,
    BicycleStateSpace,
    FirstOrderHold,
    Modes,
    SteadyState,
    first_order_hold,
    modes,
    respond,
    simulate_open_loop,
    state_space,
    steady_state,
)
from .friction import SteeringFriction, dahl_torque
from .params import VehicleParams, default_vehicle, load_vehicle
from .steering import TorqueBreakdown, handwheel_torque

__all__ = [
    "HydraulicAssist",
    "SteeringFriction",
    "dahl_torque",
    "VehicleParams",
    "default_vehicle",
    "load_vehicle",
    "BicycleStateSpace",
    "BicycleResponse",
    "FirstOrderHold",
    "Modes",
    "SteadyState",
    "TorqueBreakdown",
    "state_space",
    "modes",
    "steady_state",
    "first_order_hold",
    "respond",
    "simulate_open_loop",
    "handwheel_torque",
]
