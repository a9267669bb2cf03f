"""Pseudo-static friction law (paper section 3, eqs. 2 and 6-9, corrected) and slip.

Notation of docs/model.md: lambda is the longitudinal slip of eq. 2 (+ traction, - braking),
kappa the *sliding slip* (r*omega - u) / max(|r*omega|, floor), whose sign is the direction
of the friction force (+ pushes the contact forward).  For omega > 0 they are equal.  The
curve's equations are compiled (:mod:`skidsteer_sim.model.compiled`): the integrator's inner
loop calls them, and so does any Python caller, through :class:`FrictionCurve`'s methods.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from skidsteer_sim.model.compiled import compiled
from skidsteer_sim.model.parameters import ModelParameters


class FrictionCurve(NamedTuple):
    """mu(lambda) of eqs. 6-9: slope K up to the peak slip lambda_m, then falling to mu_s.

    ``stiffness`` is K, ``peak_slip`` lambda_m, ``sliding_ratio`` alpha = mu_s / mu_p.
    """

    stiffness: float
    peak_slip: float
    sliding_ratio: float

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> FrictionCurve:
        """The curve of ``friction_stiffness``, ``peak_slip`` and ``sliding_ratio``."""
        return cls(params.friction_stiffness, params.peak_slip, params.sliding_ratio)

    def sigma_1(self, abs_slip: float) -> float:
        """sigma_1(|lambda|) of eq. 8 (eq. 9 mirrors it: sigma_1 is even in lambda)."""
        return float(sigma_1(self, float(abs_slip)))

    def sigma_2(self, abs_slip: float) -> float:
        """sigma_2(|lambda|) of eq. 8, with the corrected denominator (1 - lambda_m)."""
        return float(sigma_2(self, float(abs_slip)))

    def coefficient(self, slip: float) -> float:
        """Signed mu(lambda) of eq. 7 (see :func:`coefficient`)."""
        return float(coefficient(self, float(slip)))

    def secant(self, sliding_slip: float) -> float:
        """mu(clamp(kappa)) / kappa (see :func:`secant`)."""
        return float(secant(self, float(sliding_slip)))

    def slope(self, sliding_slip: float, floor_falling: bool = True) -> float:
        """D mu / d kappa (see :func:`slope`)."""
        return float(slope(self, float(sliding_slip), bool(floor_falling)))

    def secant_slope(self, sliding_slip: float) -> float:
        """d(secant)/d kappa (see :func:`secant_slope`)."""
        return float(secant_slope(self, float(sliding_slip)))


@compiled
def sigma_1(curve: FrictionCurve, abs_slip: float) -> float:
    """sigma_1(|lambda|) of eq. 8: 0 below the peak, (1 - alpha l_m) l_m / (1 - l_m) beyond."""
    peak = curve.peak_slip
    if abs_slip < peak:
        return 0.0
    return (1.0 - curve.sliding_ratio * peak) / (1.0 - peak) * peak


@compiled
def sigma_2(curve: FrictionCurve, abs_slip: float) -> float:
    """sigma_2(|lambda|) of eq. 8: 1 below the peak, -(1 - alpha) lambda_m / (1 - lambda_m)."""
    peak = curve.peak_slip
    if abs_slip < peak:
        return 1.0
    return -(1.0 - curve.sliding_ratio) / (1.0 - peak) * peak


@compiled
def coefficient(curve: FrictionCurve, slip: float) -> float:
    """Signed mu(lambda) = sgn(lambda) K [sigma_1 + sigma_2 |lambda|] (eq. 7), |lambda| <= 1.

    Odd in lambda, continuous at +/-lambda_m, mu(+/-1) = +/-mu_s.  ``slip`` is clamped to
    [-1, 1] first, as the paper clamps braking slip (section 2).
    """
    magnitude = min(abs(slip), 1.0)
    mu = curve.stiffness * (sigma_1(curve, magnitude) + sigma_2(curve, magnitude) * magnitude)
    return math.copysign(mu, slip)


@compiled
def secant(curve: FrictionCurve, sliding_slip: float) -> float:
    """mu(clamp(kappa)) / kappa for the *unclamped* kappa; equals K at kappa = 0.

    The force of a contact is -N * secant / D times its sliding velocity (docs/model.md),
    which keeps it anti-parallel to the sliding velocity even where kappa is clamped.
    """
    magnitude = abs(sliding_slip)
    if magnitude <= curve.peak_slip:
        return curve.stiffness
    return coefficient(curve, magnitude) / magnitude


@compiled
def slope(curve: FrictionCurve, sliding_slip: float, floor_falling: bool) -> float:
    """D mu / d kappa of the clamped law.

    K below the peak, 0 beyond the clamp, and between them the falling slope K sigma_2 =
    -(1 - alpha) K lambda_m / (1 - lambda_m), or 0 with ``floor_falling``: the integrator is
    never handed negative damping (docs/model.md, "Integration"); Newton's method takes the
    exact slope.
    """
    magnitude = abs(sliding_slip)
    if magnitude < curve.peak_slip:
        return curve.stiffness
    if floor_falling or magnitude >= 1.0:
        return 0.0
    return curve.stiffness * sigma_2(curve, magnitude)


@compiled
def secant_slope(curve: FrictionCurve, sliding_slip: float) -> float:
    """d(secant)/d kappa: 0 below the peak, (mu' kappa - mu) / kappa^2 beyond (odd in kappa)."""
    magnitude = abs(sliding_slip)
    if magnitude <= curve.peak_slip:
        return 0.0
    mu = coefficient(curve, magnitude)
    rising = 0.0 if magnitude >= 1.0 else curve.stiffness * sigma_2(curve, magnitude)
    even_part = (rising * magnitude - mu) / (magnitude * magnitude)
    return even_part if sliding_slip > 0.0 else -even_part


@compiled
def slip_denominator(rim_speed: float, slip_speed_floor: float) -> float:
    """D = max(|r*omega|, slip_speed_floor) > 0: the regularised denominator of eq. 2."""
    return max(abs(rim_speed), slip_speed_floor)


def sliding_slip(rim_speed: float, contact_speed: float, slip_speed_floor: float) -> float:
    """Kappa = (r*omega - u) / D, unclamped; its sign is the direction of the friction force."""
    return (rim_speed - contact_speed) / float(slip_denominator(rim_speed, slip_speed_floor))


def longitudinal_slip(rim_speed: float, contact_speed: float, slip_speed_floor: float) -> float:
    """Lambda of eq. 2 with the paper's clamp to [-1, 1] and the regularisation of D.

    + traction, - braking, as in the paper.  For omega != 0 it is (r*omega - u)/(r*omega);
    for a stopped wheel the reference direction is that of the contact motion, so a
    stopped wheel dragged along the ground reports full braking (-1).
    """
    kappa = sliding_slip(rim_speed, contact_speed, slip_speed_floor)
    if rim_speed != 0.0:
        direction = math.copysign(1.0, rim_speed)
    elif contact_speed != 0.0:
        direction = math.copysign(1.0, contact_speed)
    else:
        direction = 1.0
    return max(-1.0, min(1.0, direction * kappa))
