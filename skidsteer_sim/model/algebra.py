"""The small value types the model's parts pass each other (no behaviour, no imports).

Their own module so that the vehicle model, the powertrains and the integrator can name them
without importing one another.
"""

from __future__ import annotations

from typing import NamedTuple

Vector3 = tuple[float, float, float]
Matrix3 = tuple[Vector3, Vector3, Vector3]
WheelPair = tuple[float, float]


class DriveLinearisation(NamedTuple):
    """How the contact forces depend on the wheel speeds, for a powertrain with state.

    ``side_forces``: traction (F1 + F2, F3 + F4) of each side, N; ``resultant_by_omega``:
    d(Fx, Fy, Mz)/d(omega_left, omega_right) as two columns; ``side_by_velocity``:
    d(side force)/d(vx, vy, yaw_rate) per side; ``side_by_omega``: d(side force)/d(own omega).
    """

    side_forces: tuple[float, float]
    resultant_by_omega: tuple[Vector3, Vector3]
    side_by_velocity: tuple[Vector3, Vector3]
    side_by_omega: tuple[float, float]
