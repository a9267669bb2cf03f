"""Pseudo-static friction law (paper section 3, eqs. 2 and 6-9, corrected) and slip.

Notation of docs/model.md: lambda is the longitudinal slip of eq. 2 (+ traction, - braking),
kappa the *sliding slip* (r*omega - u) / max(|r*omega|, floor), whose sign is the direction
of the friction force (+ pushes the contact forward).  For omega > 0 they are equal.
The scalar methods run in the integrator's inner loop (Python floats); the ``*_of`` methods
are the same curve over numpy arrays, for many operating points at once (a test pins them to
the scalar ones).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.parameters import ModelParameters

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class FrictionCurve:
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
        peak = self.peak_slip
        if abs_slip < peak:
            return 0.0
        return (1.0 - self.sliding_ratio * peak) / (1.0 - peak) * peak

    def sigma_2(self, abs_slip: float) -> float:
        """sigma_2(|lambda|) of eq. 8, with the corrected denominator (1 - lambda_m)."""
        peak = self.peak_slip
        if abs_slip < peak:
            return 1.0
        return -(1.0 - self.sliding_ratio) / (1.0 - peak) * peak

    def coefficient(self, slip: float) -> float:
        """Signed mu(lambda) = sgn(lambda) K [sigma_1 + sigma_2 |lambda|] (eq. 7), |lambda| <= 1.

        Odd in lambda, continuous at +/-lambda_m, mu(+/-1) = +/-mu_s.  ``slip`` is clamped to
        [-1, 1] first, as the paper clamps braking slip (section 2).
        """
        magnitude = min(abs(slip), 1.0)
        mu = self.stiffness * (self.sigma_1(magnitude) + self.sigma_2(magnitude) * magnitude)
        return math.copysign(mu, slip)

    def secant(self, sliding_slip: float) -> float:
        """mu(clamp(kappa)) / kappa for the *unclamped* kappa; equals K at kappa = 0.

        The force of a contact is -N * secant / D times its sliding velocity (docs/model.md),
        which keeps it anti-parallel to the sliding velocity even where kappa is clamped.
        """
        magnitude = abs(sliding_slip)
        if magnitude <= self.peak_slip:
            return self.stiffness
        return self.coefficient(magnitude) / magnitude

    def slope(self, sliding_slip: float) -> float:
        """D mu / d kappa of the clamped law, floored at 0 (for the integrator's Jacobian).

        The exact slope is K sigma_2(|kappa|) inside |kappa| < 1 and 0 beyond the clamp; beyond
        the peak it is negative, -(1 - alpha) K lambda_m / (1 - lambda_m), and is floored to 0
        so that the integrator is never handed negative damping (docs/model.md, "Integration").
        """
        return self.stiffness if abs(sliding_slip) < self.peak_slip else 0.0

    def secant_slope(self, sliding_slip: float) -> float:
        """d(secant)/d kappa: 0 below the peak, (mu' kappa - mu) / kappa^2 beyond (odd in kappa)."""
        magnitude = abs(sliding_slip)
        if magnitude <= self.peak_slip:
            return 0.0
        mu = self.coefficient(magnitude)
        slope = 0.0 if magnitude >= 1.0 else self.stiffness * self.sigma_2(magnitude)
        even_part = (slope * magnitude - mu) / (magnitude * magnitude)
        return even_part if sliding_slip > 0.0 else -even_part

    def coefficient_of(self, magnitude: FloatArray) -> FloatArray:
        """mu(|kappa|) of eq. 7 over an array of |kappa| (clamped to 1), >= 0."""
        clamped = np.minimum(magnitude, 1.0)
        beyond_1, beyond_2 = self.sigma_1(1.0), self.sigma_2(1.0)  # eq. 8 beyond the peak
        falling = beyond_1 + beyond_2 * clamped
        return self.stiffness * np.where(clamped < self.peak_slip, clamped, falling)

    def secant_of(self, sliding_slip: FloatArray) -> FloatArray:
        """:meth:`secant` over an array of kappa."""
        magnitude = np.abs(sliding_slip)
        beyond = magnitude > self.peak_slip
        safe = np.where(beyond, magnitude, 1.0)
        return np.where(beyond, self.coefficient_of(safe) / safe, self.stiffness)

    def slope_of(self, sliding_slip: FloatArray, *, floor_falling: bool) -> FloatArray:
        """D mu / d kappa over an array.

        K below the peak, 0 beyond the clamp, and between them the falling slope K sigma_2,
        or 0 with ``floor_falling`` (as :meth:`slope`).
        """
        magnitude = np.abs(sliding_slip)
        falling = 0.0 if floor_falling else self.stiffness * self.sigma_2(1.0)
        inside = np.where(magnitude < 1.0, falling, 0.0)
        return np.where(magnitude < self.peak_slip, self.stiffness, inside)

    def secant_slope_of(self, sliding_slip: FloatArray) -> FloatArray:
        """:meth:`secant_slope` over an array of kappa (odd in kappa)."""
        magnitude = np.abs(sliding_slip)
        beyond = magnitude > self.peak_slip
        safe = np.where(beyond, magnitude, 1.0)
        slope = self.slope_of(safe, floor_falling=False)
        even_part = (slope * safe - self.coefficient_of(safe)) / (safe * safe)
        odd = np.where(sliding_slip > 0.0, even_part, -even_part)
        return np.where(beyond, odd, 0.0)


def slip_denominator_of(rim_speed: FloatArray, slip_speed_floor: float) -> FloatArray:
    """:func:`slip_denominator` over an array of rim speeds."""
    return np.maximum(np.abs(rim_speed), slip_speed_floor)


def slip_denominator(rim_speed: float, slip_speed_floor: float) -> float:
    """D = max(|r*omega|, slip_speed_floor) > 0: the regularised denominator of eq. 2."""
    return max(abs(rim_speed), slip_speed_floor)


def sliding_slip(rim_speed: float, contact_speed: float, slip_speed_floor: float) -> float:
    """Kappa = (r*omega - u) / D, unclamped; its sign is the direction of the friction force."""
    return (rim_speed - contact_speed) / slip_denominator(rim_speed, slip_speed_floor)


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
