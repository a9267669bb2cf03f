"""Tyre force laws: the force of one contact from its sliding velocity, rim speed and load.

A law is two small classes: its *kernel*, a NamedTuple of the law's numbers whose static
methods ``force`` and ``gradient`` are the compiled equations (what the integrator calls,
through :func:`tyre_force` and :func:`tyre_gradient`, by the kernel's type), and a
:class:`TyreForceLaw` subclass registered under the name that the parameter
``tyre_force_law`` chooses, which builds the kernel from the parameters (the parameter's
choices and description are read from the registry).  Adding a law = those two classes (here
or anywhere imported by the model) + its tests.  Every law gives the force in the secant form
of docs/model.md, F = -C (s_x, s_y), anti-parallel to the sliding velocity
s = (u_x - r*omega, u_y), so that it stays finite where the paper's slip and angle are 0/0.
"""

from __future__ import annotations

import math
from abc import ABC
from typing import Any, NamedTuple

from skidsteer_sim.model import friction
from skidsteer_sim.model.compiled import compiled, variant_method
from skidsteer_sim.model.friction import FrictionCurve, slip_denominator
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.registry import Registered, Registry

Gradient = tuple[float, float, float, float]
TYRE_FORCE_LAWS: Registry[TyreForceLaw] = Registry("tyre force law")
# (F, P) = tyre_force(kernel, rim_speed, sliding_x, sliding_y, load), N;
# (g11, g12, g21, g22) = tyre_gradient(kernel, ..., floor_falling): d(F, P)/d(s_x, s_y).
tyre_force = variant_method("force")
tyre_gradient = variant_method("gradient")


class TyreForceLaw(Registered, ABC):
    """The force law of one contact; subclasses are chosen by name (``tyre_force_law``).

    ``kernel`` is the law's numbers with its compiled equations (see the module's text).
    """

    registry = TYRE_FORCE_LAWS
    kernel: Any

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        """The law of this class with the numbers of ``params``."""
        raise NotImplementedError(f"{cls.__name__} does not say how to build its kernel")

    @property
    def curve(self) -> FrictionCurve:
        """The friction curve the law follows."""
        curve: FrictionCurve = self.kernel.curve
        return curve

    @property
    def slip_speed_floor(self) -> float:
        """The smallest denominator of a slip, m/s."""
        return float(self.kernel.slip_speed_floor)

    def force(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> tuple[float, float]:
        """(F, P): longitudinal and lateral force of the contact on the robot, N."""
        along, across = tyre_force(self.kernel, float(rim_speed), float(sliding_x),
                                   float(sliding_y), float(load))  # fmt: skip
        return float(along), float(across)

    def gradient(
        self,
        rim_speed: float,
        sliding_x: float,
        sliding_y: float,
        load: float,
        *,
        floor_falling: bool = True,
    ) -> Gradient:
        """d(F, P)/d(s_x, s_y) as (g11, g12, g21, g22), N/(m/s).

        With ``floor_falling`` (the integrator's) the falling slope beyond the peak is
        floored at 0; without, exact (Newton's method).
        """
        g11, g12, g21, g22 = tyre_gradient(self.kernel, float(rim_speed), float(sliding_x),
                                           float(sliding_y), float(load),
                                           bool(floor_falling))  # fmt: skip
        return float(g11), float(g12), float(g21), float(g22)


class PaperKernel(NamedTuple):
    """Eqs. 10-13 and 15 in secant form: C from the longitudinal sliding slip alone."""

    curve: FrictionCurve
    slip_speed_floor: float

    @staticmethod
    @compiled
    def force(
        law: PaperKernel, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> tuple[float, float]:
        """-C (s_x, s_y) with C = N mu(kappa)/kappa / D, kappa the longitudinal sliding slip."""
        denominator = slip_denominator(rim_speed, law.slip_speed_floor)
        kappa = sliding_x / denominator
        coefficient = load * friction.secant(law.curve, kappa) / denominator
        return -coefficient * sliding_x, -coefficient * sliding_y

    @staticmethod
    @compiled
    def gradient(
        law: PaperKernel,
        rim_speed: float,
        sliding_x: float,
        sliding_y: float,
        load: float,
        floor_falling: bool,
    ) -> tuple[float, float, float, float]:
        """C depends on s_x only: dC/ds_x = N secant'(kappa) / D^2."""
        denominator = slip_denominator(rim_speed, law.slip_speed_floor)
        kappa = sliding_x / denominator
        coefficient = load * friction.secant(law.curve, kappa) / denominator
        tangent = load * friction.slope(law.curve, kappa, floor_falling) / denominator
        slope = load * friction.secant_slope(law.curve, kappa) / (denominator * denominator)
        return -tangent, 0.0, -sliding_y * slope, -coefficient


class PaperTyreLaw(TyreForceLaw, name="paper"):
    """Eqs. 10-13 and 15: F = N mu(lambda), P = F tan(theta), in secant form -C (s_x, s_y).

    C depends on the longitudinal sliding slip only, so the lateral force is not bounded by
    the friction circle (docs/model.md, correction 10).
    """

    summary = (
        "mu(longitudinal slip) with the lateral force P = F tan(theta) (eqs. 10-13; unbounded "
        "laterally, so a stopped side pins the robot), identical to 'friction_circle' below "
        "the peak slip"
    )

    def __init__(self, curve: FrictionCurve, slip_speed_floor: float) -> None:
        self.kernel = PaperKernel(curve, slip_speed_floor)

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        """The curve and slip floor of ``params``."""
        return cls(FrictionCurve.from_parameters(params), params.slip_speed_floor)


@compiled
def circle_force(
    curve: FrictionCurve,
    denominator: float,
    ratio: float,
    sliding_x: float,
    sliding_y: float,
    load: float,
) -> tuple[float, float]:
    """-C (s_x, k s_y) with C = N mu(kappa)/kappa / D and kappa = |(s_x, k s_y)| / D."""
    lateral = ratio * sliding_y
    kappa = math.hypot(sliding_x, lateral) / denominator
    coefficient = load * friction.secant(curve, kappa) / denominator
    return -coefficient * sliding_x, -coefficient * lateral


@compiled
def circle_gradient(
    curve: FrictionCurve,
    denominator: float,
    ratio: float,
    sliding_x: float,
    sliding_y: float,
    load: float,
    floor_falling: bool,
) -> tuple[float, float, float, float]:
    """-C A below the peak; beyond it -C A - (T - C) u (A u)^T, u = e / |e|, A = diag(1, k).

    T is the tangent slope N mu'(kappa) / D (floored at 0 with ``floor_falling``).
    """
    lateral = ratio * sliding_y
    speed = math.hypot(sliding_x, lateral)
    kappa = speed / denominator
    coefficient = load * friction.secant(curve, kappa) / denominator
    if kappa <= curve.peak_slip:
        return -coefficient, 0.0, 0.0, -coefficient * ratio
    tangent = load * friction.slope(curve, kappa, floor_falling) / denominator
    excess = tangent - coefficient
    unit_x, unit_y = sliding_x / speed, lateral / speed
    return (
        -coefficient - excess * unit_x * unit_x,
        -excess * unit_x * (ratio * unit_y),
        -excess * unit_x * unit_y,
        -coefficient * ratio - excess * unit_y * (ratio * unit_y),
    )


class FrictionCircleKernel(NamedTuple):
    """The friction circle on the rim speed's slip: D = max(|r omega|, floor)."""

    curve: FrictionCurve
    slip_speed_floor: float
    lateral_stiffness_ratio: float

    @staticmethod
    @compiled
    def force(
        law: FrictionCircleKernel,
        rim_speed: float,
        sliding_x: float,
        sliding_y: float,
        load: float,
    ) -> tuple[float, float]:
        """:func:`circle_force` with D the regularised rim speed (eq. 2)."""
        denominator = slip_denominator(rim_speed, law.slip_speed_floor)
        return circle_force(law.curve, denominator, law.lateral_stiffness_ratio, sliding_x,
                            sliding_y, load)  # fmt: skip

    @staticmethod
    @compiled
    def gradient(
        law: FrictionCircleKernel,
        rim_speed: float,
        sliding_x: float,
        sliding_y: float,
        load: float,
        floor_falling: bool,
    ) -> tuple[float, float, float, float]:
        """:func:`circle_gradient` with D the regularised rim speed."""
        denominator = slip_denominator(rim_speed, law.slip_speed_floor)
        return circle_gradient(law.curve, denominator, law.lateral_stiffness_ratio, sliding_x,
                               sliding_y, load, floor_falling)  # fmt: skip


class FrictionCircleTyreLaw(TyreForceLaw, name="friction_circle"):
    """Combined slip normalised by the stiffnesses: the resultant never exceeds mu_p N.

    With e = (s_x, k s_y) (k = ``lateral_stiffness_ratio``) and kappa = |e| / D, the force is
    -N mu(kappa)/kappa e / D: stiffness K along the wheel and k K across it below the peak,
    |force| = N mu(kappa) <= N mu_p everywhere, and force . s <= 0 (it never drives the
    sliding).  For k = 1 it lies along the sliding velocity and equals the paper's law below
    the peak slip (docs/model.md, "Bounded contact law").
    """

    summary = (
        "mu(|sliding velocity| / D) along the sliding direction, D the rim speed, never above "
        "mu_p*N (the default: real tyres pivot)"
    )

    def __init__(
        self, curve: FrictionCurve, slip_speed_floor: float, lateral_stiffness_ratio: float = 1.0
    ) -> None:
        self.kernel = FrictionCircleKernel(curve, slip_speed_floor, lateral_stiffness_ratio)

    @property
    def lateral_stiffness_ratio(self) -> float:
        """k: the lateral stiffness over the longitudinal one."""
        return float(self.kernel.lateral_stiffness_ratio)

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        """The law with ``lateral_stiffness_ratio`` besides the curve and slip floor."""
        curve = FrictionCurve.from_parameters(params)
        return cls(curve, params.slip_speed_floor, params.lateral_stiffness_ratio)


class SlidingSpeedKernel(NamedTuple):
    """The friction circle with a constant denominator V: kappa = |(s_x, k s_y)| / V."""

    curve: FrictionCurve
    slip_speed_floor: float
    lateral_stiffness_ratio: float
    reference_speed: float

    @staticmethod
    @compiled
    def force(
        law: SlidingSpeedKernel,
        rim_speed: float,
        sliding_x: float,
        sliding_y: float,
        load: float,
    ) -> tuple[float, float]:
        """:func:`circle_force` with D = V, whatever the rim speed."""
        return circle_force(law.curve, law.reference_speed, law.lateral_stiffness_ratio,
                            sliding_x, sliding_y, load)  # fmt: skip

    @staticmethod
    @compiled
    def gradient(
        law: SlidingSpeedKernel,
        rim_speed: float,
        sliding_x: float,
        sliding_y: float,
        load: float,
        floor_falling: bool,
    ) -> tuple[float, float, float, float]:
        """:func:`circle_gradient` with D = V."""
        return circle_gradient(law.curve, law.reference_speed, law.lateral_stiffness_ratio,
                               sliding_x, sliding_y, load, floor_falling)  # fmt: skip


class SlidingSpeedTyreLaw(FrictionCircleTyreLaw, name="sliding_speed"):
    """The friction circle on the sliding speed: kappa = |(s_x, k s_y)| / V, V a constant.

    The curve's slip is the sliding speed in units of V (``sliding_reference_speed``), not a
    ratio to the rim speed, as in a regularised Coulomb contact (ODE's and Gazebo's slip).  In
    steady turning the two sides then slide at equal and opposite speeds, so the robot keeps
    the mean rim speed: with equal loads and below the peak it is exactly diff-drive with the
    track multiplier 1 + k L^2 / W^2, at every turn ratio.  Under the rim-speed slip the two sides'
    contacts differ in a turn, and the robot's speed departs from the mean rim speed.
    """

    summary = (
        "the friction circle with D = sliding_reference_speed instead of the rim speed (a "
        "regularised Coulomb contact: the robot keeps its mean rim speed in turns)"
    )

    def __init__(
        self,
        curve: FrictionCurve,
        slip_speed_floor: float,
        lateral_stiffness_ratio: float = 1.0,
        reference_speed: float = 1.0,
    ) -> None:
        self.kernel = SlidingSpeedKernel(curve, slip_speed_floor, lateral_stiffness_ratio,
                                         reference_speed)  # fmt: skip

    @property
    def reference_speed(self) -> float:
        """V, m/s."""
        return float(self.kernel.reference_speed)

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        """The law with ``sliding_reference_speed`` besides what the friction circle takes."""
        curve = FrictionCurve.from_parameters(params)
        return cls(curve, params.slip_speed_floor, params.lateral_stiffness_ratio,
                   params.sliding_reference_speed)  # fmt: skip


