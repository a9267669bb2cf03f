"""The physics of a four-wheel skid-steer (Rousseau & Ha 2013, after Yi et al. 2007), corrected.

numpy and scipy only: nothing here imports ROS, bags, plots or another part of skidsteer_sim
but the parameter-spec engine (a test enforces it).  The parts:

- :class:`ModelParameters`: the model's parameter table;
- :class:`TyreForceLaw` (``paper``, ``friction_circle``), :class:`VehicleModel`
  (``full``, ``reduced``) and :class:`Powertrain` (``ideal``, ``motor``): the variants,
  chosen by name once, by :func:`vehicle_model`;
- :class:`Integrator`: the L-stable Rosenbrock stepper, given a vehicle model;
- :func:`simulate` (tick by tick, as the node), :func:`simulate_batch` (outputs at a rate of
  your choice, steps not tied to the tick) and :func:`solve_steady_state`;
  :func:`solve_steady_states` solves many operating points at once (numpy, Newton).
"""

from skidsteer_sim.model.commands import RAD_PER_S_PER_RPM, CommandProfile, Segment, rpm
from skidsteer_sim.model.friction import FrictionCurve, longitudinal_slip, sliding_slip
from skidsteer_sim.model.integrator import Integrator
from skidsteer_sim.model.observables import MotionOutputs, Observables, motion_outputs, observe
from skidsteer_sim.model.parameters import ModelParameters, model_parameters
from skidsteer_sim.model.powertrain import (
    POWERTRAINS,
    CommandDelay,
    IdealPowertrain,
    MotorPowertrain,
    Powertrain,
)
from skidsteer_sim.model.state import State, TickStats
from skidsteer_sim.model.steady_state import (
    Equilibria,
    SteadyState,
    SteadyStateError,
    SteadyStates,
    fit_track_multiplier,
    solve_steady_state,
    solve_steady_states,
    stable_equilibria,
)
from skidsteer_sim.model.trajectory import Trajectory, simulate, simulate_batch
from skidsteer_sim.model.tyre import (
    TYRE_FORCE_LAWS,
    FrictionCircleTyreLaw,
    PaperTyreLaw,
    SlidingSpeedTyreLaw,
    TyreForceLaw,
)
from skidsteer_sim.model.vehicle import (
    VEHICLE_MODELS,
    OperativeConstraintModel,
    PlanarRigidBody,
    VehicleModel,
    WheelForces,
    rim_speeds,
    vehicle_model,
)
from skidsteer_sim.model.wheel_odometry import (
    WheelOdometry,
    twist_for_wheel_speeds,
    wheel_speeds_for_twist,
)

__all__ = [
    "POWERTRAINS",
    "RAD_PER_S_PER_RPM",
    "TYRE_FORCE_LAWS",
    "VEHICLE_MODELS",
    "CommandDelay",
    "CommandProfile",
    "Equilibria",
    "FrictionCircleTyreLaw",
    "FrictionCurve",
    "IdealPowertrain",
    "Integrator",
    "ModelParameters",
    "MotionOutputs",
    "MotorPowertrain",
    "Observables",
    "OperativeConstraintModel",
    "PaperTyreLaw",
    "PlanarRigidBody",
    "Powertrain",
    "Segment",
    "SlidingSpeedTyreLaw",
    "State",
    "SteadyState",
    "SteadyStateError",
    "SteadyStates",
    "TickStats",
    "Trajectory",
    "TyreForceLaw",
    "VehicleModel",
    "WheelForces",
    "WheelOdometry",
    "fit_track_multiplier",
    "longitudinal_slip",
    "model_parameters",
    "motion_outputs",
    "observe",
    "rim_speeds",
    "rpm",
    "simulate",
    "simulate_batch",
    "sliding_slip",
    "solve_steady_state",
    "solve_steady_states",
    "stable_equilibria",
    "twist_for_wheel_speeds",
    "vehicle_model",
    "wheel_speeds_for_twist",
]
