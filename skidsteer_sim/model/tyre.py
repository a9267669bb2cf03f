"""Tyre force laws: the force of one contact from its sliding velocity, rim speed and load.

A law is a :class:`TyreForceLaw` subclass registered under the name that the parameter
``tyre_force_law`` chooses (its choices and description are read from the registry: every
registered name, each class's ``summary``).  Adding a law = one subclass here (or anywhere
imported by the model) + its tests.  Every law gives the force in the secant form of docs/model.md,
F = -C (s_x, s_y), anti-parallel to the sliding velocity s = (u_x - r*omega, u_y), so that it
stays finite where the paper's slip and angle are 0/0.  Each law has two forms of the same
equations: ``force``/``gradient`` on floats (the integrator's inner loop, where numpy's
per-call cost would dominate) and ``force_of``/``gradient_of`` on numpy arrays (many contacts
or operating points at once: the steady-state and calibration solvers); a test pins them
to each other.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.friction import FrictionCurve, slip_denominator, slip_denominator_of
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.registry import Registered, Registry

Gradient = tuple[float, float, float, float]
FloatArray = npt.NDArray[np.float64]
GradientArrays = tuple[FloatArray, FloatArray, FloatArray, FloatArray]
Load = float | FloatArray  # N; an array broadcasts against the sliding velocities
TYRE_FORCE_LAWS: Registry[TyreForceLaw] = Registry("tyre force law")


def _elementwise(
    method: Callable[[float, float, float, float], tuple[float, ...]], *arrays: Any
) -> FloatArray:
    """``method`` of each element of the broadcast arrays, stacked along a last axis."""
    broadcast = np.broadcast_arrays(*arrays)
    columns = [array.ravel().tolist() for array in broadcast]
    rows = [method(*values) for values in zip(*columns, strict=True)]
    return np.array(rows, dtype=float).reshape((*broadcast[0].shape, -1))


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
    def force(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> tuple[float, float]:
        """(F, P): longitudinal and lateral force of the contact on the robot, N."""

    @abstractmethod
    def gradient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> Gradient:
        """d(F, P)/d(s_x, s_y) as (g11, g12, g21, g22), N/(m/s), for the integrator."""

    def force_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray]:
        """:meth:`force` over arrays (elementwise, ``load`` broadcast).

        This default loops over :meth:`force`; the laws here override it with numpy.
        """
        forces = _elementwise(self.force, rim_speed, sliding_x, sliding_y, load)
        return forces[..., 0], forces[..., 1]

    def gradient_of(self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray,
                    load: Load, *, floor_falling: bool) -> GradientArrays:  # fmt: skip
        """d(F, P)/d(s_x, s_y) over arrays.

        Exact (for Newton), or with ``floor_falling`` the falling slope beyond the peak
        floored at 0, as :meth:`gradient` (for the integrator).  This default loops over
        :meth:`gradient` whatever ``floor_falling`` says (Newton then converges, linearly
        where the gradient is approximate); the laws here override it with numpy.
        """
        del floor_falling
        parts = _elementwise(self.gradient, rim_speed, sliding_x, sliding_y, load)
        return parts[..., 0], parts[..., 1], parts[..., 2], parts[..., 3]

    def secant_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray]:
        """(c_x, c_y) >= 0 with force ~ -(c_x s_x, c_y s_y): a gradient continuous in the state.

        A W-method given diag(-c_x, -c_y) as the tyre's gradient stays second order, and its
        result is continuous in the state and the parameters (the tangent jumps at the peak
        slip); the calibration's finite differences need that.  This default uses the
        diagonal of the floored gradient; the laws here override it with their secant.
        """
        g11, _g12, _g21, g22 = self.gradient_of(rim_speed, sliding_x, sliding_y, load,
                                                floor_falling=True)  # fmt: skip
        return -g11, -g22

    def force_and_secant_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(F, P, c_x, c_y): :meth:`force_of` and :meth:`secant_of` of the same contacts.

        A W-method step with the secant gradient needs both at its first stage; the laws here
        share their terms between the two.
        """
        longitudinal, lateral = self.force_of(rim_speed, sliding_x, sliding_y, load)
        along, across = self.secant_of(rim_speed, sliding_x, sliding_y, load)
        return longitudinal, lateral, along, across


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

    def force(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> tuple[float, float]:
        """-C (s_x, s_y) with C = N mu(kappa)/kappa / D, kappa the longitudinal sliding slip."""
        denominator = slip_denominator(rim_speed, self.slip_speed_floor)
        kappa = sliding_x / denominator
        coefficient = load * self.curve.secant(kappa) / denominator
        return -coefficient * sliding_x, -coefficient * sliding_y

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

    def _secant_terms_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(D, kappa, C) over arrays: what the force, its gradient and its secant share."""
        denominator = slip_denominator_of(rim_speed, self.slip_speed_floor)
        kappa = sliding_x / denominator
        return denominator, kappa, load * self.curve.secant_of(kappa) / denominator

    def force_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray]:
        """:meth:`force` over arrays."""
        _denominator, _kappa, coefficient = self._secant_terms_of(rim_speed, sliding_x, load)
        return -coefficient * sliding_x, -coefficient * sliding_y

    def gradient_of(self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray,
                    load: Load, *, floor_falling: bool) -> GradientArrays:  # fmt: skip
        """:meth:`gradient` over arrays, exact unless ``floor_falling``."""
        denominator, kappa, coefficient = self._secant_terms_of(rim_speed, sliding_x, load)
        tangent = load * self.curve.slope_of(kappa, floor_falling=floor_falling) / denominator
        slope = load * self.curve.secant_slope_of(kappa) / (denominator * denominator)
        return -tangent, np.zeros_like(tangent), -sliding_y * slope, -coefficient

    def secant_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray]:
        """C on both axes: the force is exactly -C (s_x, s_y)."""
        _denominator, _kappa, coefficient = self._secant_terms_of(rim_speed, sliding_x, load)
        return coefficient, coefficient

    def force_and_secant_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """:meth:`force_of` and :meth:`secant_of` from one evaluation of C."""
        _denominator, _kappa, coefficient = self._secant_terms_of(rim_speed, sliding_x, load)
        return -coefficient * sliding_x, -coefficient * sliding_y, coefficient, coefficient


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
        super().__init__(curve, slip_speed_floor)
        self.lateral_stiffness_ratio = lateral_stiffness_ratio

    def denominator(self, rim_speed: float) -> float:
        """D of kappa = |e| / D: the rim speed, regularised (eq. 2)."""
        return slip_denominator(rim_speed, self.slip_speed_floor)

    def denominator_of(self, rim_speed: FloatArray) -> FloatArray:
        """:meth:`denominator` over an array of rim speeds."""
        return slip_denominator_of(rim_speed, self.slip_speed_floor)

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        """The law with ``lateral_stiffness_ratio`` besides the curve and slip floor."""
        curve = FrictionCurve.from_parameters(params)
        return cls(curve, params.slip_speed_floor, params.lateral_stiffness_ratio)

    def force(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> tuple[float, float]:
        """-C (s_x, k s_y) with C = N mu(kappa)/kappa / D and kappa = |(s_x, k s_y)| / D."""
        denominator = self.denominator(rim_speed)
        lateral = self.lateral_stiffness_ratio * sliding_y
        kappa = math.hypot(sliding_x, lateral) / denominator
        coefficient = load * self.curve.secant(kappa) / denominator
        return -coefficient * sliding_x, -coefficient * lateral

    def gradient(
        self, rim_speed: float, sliding_x: float, sliding_y: float, load: float
    ) -> Gradient:
        """-C A below the peak; beyond it -C A - (T - C) u (A u)^T, u = e / |e|, A = diag(1, k).

        T is the tangent slope N mu'(kappa) / D, floored at 0.
        """
        ratio = self.lateral_stiffness_ratio
        denominator = self.denominator(rim_speed)
        lateral = ratio * sliding_y
        speed = math.hypot(sliding_x, lateral)
        kappa = speed / denominator
        coefficient = load * self.curve.secant(kappa) / denominator
        if kappa <= self.curve.peak_slip:
            return -coefficient, 0.0, 0.0, -coefficient * ratio
        tangent = load * self.curve.slope(kappa) / denominator
        unit_x, unit_y = sliding_x / speed, lateral / speed
        gradient: Gradient = _circle_gradient(coefficient, tangent - coefficient, unit_x, unit_y,
                                              ratio)  # fmt: skip
        return gradient

    def _secant_terms_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """(D, k s_y, |e|, kappa, C) over arrays: what the force, gradient and secant share."""
        denominator = self.denominator_of(rim_speed)
        lateral = self.lateral_stiffness_ratio * sliding_y
        speed = np.hypot(sliding_x, lateral)
        kappa = speed / denominator
        coefficient = load * self.curve.secant_of(kappa) / denominator
        return denominator, lateral, speed, kappa, coefficient

    def force_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray]:
        """:meth:`force` over arrays."""
        terms = self._secant_terms_of(rim_speed, sliding_x, sliding_y, load)
        _denominator, lateral, _speed, _kappa, coefficient = terms
        return -coefficient * sliding_x, -coefficient * lateral

    def gradient_of(self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray,
                    load: Load, *, floor_falling: bool) -> GradientArrays:  # fmt: skip
        """:meth:`gradient` over arrays, exact unless ``floor_falling``."""
        terms = self._secant_terms_of(rim_speed, sliding_x, sliding_y, load)
        denominator, lateral, speed, kappa, coefficient = terms
        tangent = load * self.curve.slope_of(kappa, floor_falling=floor_falling) / denominator
        safe = np.where(speed > 0.0, speed, 1.0)
        unit_x, unit_y = sliding_x / safe, lateral / safe
        excess = np.where(kappa > self.curve.peak_slip, tangent - coefficient, 0.0)
        ratio = self.lateral_stiffness_ratio
        gradient: GradientArrays = _circle_gradient(coefficient, excess, unit_x, unit_y, ratio)
        return gradient

    def secant_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray]:
        """(C, k C): the force is exactly -(C s_x, k C s_y)."""
        coefficient = self._secant_terms_of(rim_speed, sliding_x, sliding_y, load)[-1]
        return coefficient, self.lateral_stiffness_ratio * coefficient

    def force_and_secant_of(
        self, rim_speed: FloatArray, sliding_x: FloatArray, sliding_y: FloatArray, load: Load
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """:meth:`force_of` and :meth:`secant_of` from one evaluation of C."""
        terms = self._secant_terms_of(rim_speed, sliding_x, sliding_y, load)
        _denominator, lateral, _speed, _kappa, coefficient = terms
        return (-coefficient * sliding_x, -coefficient * lateral, coefficient,
                self.lateral_stiffness_ratio * coefficient)  # fmt: skip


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
        super().__init__(curve, slip_speed_floor, lateral_stiffness_ratio)
        self.reference_speed = reference_speed

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> TyreForceLaw:
        """The law with ``sliding_reference_speed`` besides what the friction circle takes."""
        curve = FrictionCurve.from_parameters(params)
        return cls(curve, params.slip_speed_floor, params.lateral_stiffness_ratio,
                   params.sliding_reference_speed)  # fmt: skip

    def denominator(self, rim_speed: float) -> float:
        """V, whatever the rim speed."""
        del rim_speed
        return self.reference_speed

    def denominator_of(self, rim_speed: FloatArray) -> FloatArray:
        """V over the rim speeds' shape."""
        return np.full(np.shape(rim_speed), self.reference_speed)


def _circle_gradient(coefficient: Any, excess: Any, unit_x: Any, unit_y: Any, ratio: float) -> Any:
    """-C A - (T - C) u (A u)^T as (g11, g12, g21, g22): floats or arrays alike.

    ``excess`` is T - C along the normalised sliding direction u (0 below the peak).
    """
    return (
        -coefficient - excess * unit_x * unit_x,
        -excess * unit_x * (ratio * unit_y),
        -excess * unit_x * unit_y,
        -coefficient * ratio - excess * unit_y * (ratio * unit_y),
    )
