"""Tyre force laws: the force of one contact from its sliding velocity, rim speed and load.

A law is a :class:`TyreForceLaw` subclass registered under the name that the parameter
``tyre_force_law`` chooses (its ``choices`` list every registered name; a test checks that
they agree).  Adding a law = one subclass here (or anywhere imported by the model) + its name
in the choices + its tests.  Every law gives the force in the secant form of docs/model.md,
F = -C (s_x, s_y), anti-parallel to the sliding velocity s = (u_x - r*omega, u_y), so that it
stays finite where the paper's slip and angle are 0/0.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

from skidsteer_sim.model.friction import FrictionCurve, slip_denominator
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.registry import Registered, Registry

Gradient = tuple[float, float, float, float]
TYRE_FORCE_LAWS: Registry[TyreForceLaw] = Registry("tyre force law")


class TyreForceLaw(Registered, ABC):
    """The force law of one contact; subclasses are chosen by name (``tyre_force_law``)."""

    registry = TYRE_FORCE_LAWS

    def __init__(self, curve: FrictionCurve, slip_speed_floor: float) -> None:
        self.curve = curve
        self.slip_speed_floor = slip_speed_floor

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        """The law of this class with the friction curve and slip floor of ``params``."""
        return cls(FrictionCurve.from_parameters(params), params.slip_speed_floor)

    @abstractmethod
    def coefficient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> float:
        """C >= 0, force per unit sliding speed, N/(m/s): the force is -C (s_x, s_y)."""

    @abstractmethod
    def gradient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> Gradient:
        """d(F, P)/d(s_x, s_y) as (g11, g12, g21, g22), N/(m/s), for the integrator."""

    def force(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> tuple[float, float]:
        """(F, P): longitudinal and lateral force of the contact, N."""
        coefficient = self.coefficient(rim_speed, sliding_x, sliding_y, load)
        return -coefficient * sliding_x, -coefficient * sliding_y


class PaperTyreLaw(TyreForceLaw, name="paper"):
    """Eqs. 10-13 and 15: F = N mu(lambda), P = F tan(theta), in secant form.

    C depends on the longitudinal sliding slip only, so the lateral force is not bounded by
    the friction circle (docs/model.md, correction 10).
    """

    def coefficient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> float:
        """N mu(kappa)/kappa / D with kappa the longitudinal sliding slip."""
        denominator = slip_denominator(rim_speed, self.slip_speed_floor)
        kappa = sliding_x / denominator
        return load * self.curve.secant(kappa) / denominator

    def gradient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> Gradient:
        """Exact but for the falling slope of mu beyond the peak, floored at 0."""
        denominator = slip_denominator(rim_speed, self.slip_speed_floor)
        kappa = sliding_x / denominator
        coefficient = load * self.curve.secant(kappa) / denominator
        tangent = load * self.curve.slope(kappa) / denominator
        # c depends on sliding_x only: dc/dsx = N s'(kappa) / D^2.
        slope = load * self.curve.secant_slope(kappa) / (denominator * denominator)
        return -tangent, 0.0, -sliding_y * slope, -coefficient


class FrictionCircleTyreLaw(TyreForceLaw, name="friction_circle"):
    """mu(|s| / D) along the sliding direction: the resultant never exceeds mu_p N.

    Identical to the paper's law below the peak slip (both are then N K / D times s).
    """

    def coefficient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> float:
        """N mu(kappa)/kappa / D with kappa = |s| / D."""
        denominator = slip_denominator(rim_speed, self.slip_speed_floor)
        kappa = math.hypot(sliding_x, sliding_y) / denominator
        return load * self.curve.secant(kappa) / denominator

    def gradient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> Gradient:
        """C I below the peak; beyond it the tangent slope (floored at 0) along s."""
        denominator = slip_denominator(rim_speed, self.slip_speed_floor)
        speed = math.hypot(sliding_x, sliding_y)
        kappa = speed / denominator
        coefficient = load * self.curve.secant(kappa) / denominator
        if kappa <= self.curve.peak_slip:
            return -coefficient, 0.0, 0.0, -coefficient
        tangent = load * self.curve.slope(kappa) / denominator
        unit_x, unit_y = sliding_x / speed, sliding_y / speed
        excess = tangent - coefficient  # along the sliding direction
        return (
            -coefficient - excess * unit_x * unit_x,
            -excess * unit_x * unit_y,
            -excess * unit_x * unit_y,
            -coefficient - excess * unit_y * unit_y,
        )
