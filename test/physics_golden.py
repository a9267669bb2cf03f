"""Record the physics' outputs as exact digests, to prove a refactor changes no bit.

test/resources/physics_golden.json was written by this script's first version on the code
before the redesign (the physics as it was); test_physics_golden.py recomputes the same runs
with :func:`record` as plain Python (``NUMBA_DISABLE_JIT=1``: the compiled functions' own
source) and compares every digest, then compares the compiled runs with those, to 1e-12.
Rerun it (``python test/physics_golden.py > test/resources/physics_golden.json``) only for a
change that is meant to alter the physics, and say so in the commit.
"""

from __future__ import annotations

import hashlib
import json
import sys

import numpy as np

from skidsteer_sim.model import (
    CommandProfile,
    Segment,
    model_parameters,
    simulate,
    solve_steady_state,
    vehicle_model,
)

PAPER: dict[str, object] = {"tyre_force_law": "paper"}  # the default when recorded
CASES: dict[str, dict[str, object]] = {
    "paper": PAPER,
    "friction_circle": {"tyre_force_law": "friction_circle"},
    "reduced": {**PAPER, "model": "reduced"},
    "no_rotating_terms": {**PAPER, "rotating_frame_terms": False},
    "stiff": {**PAPER, "friction_stiffness": 50.0, "substep_tolerance": 1e-6},
    "soft_heavy": {**PAPER, "friction_stiffness": 1.0, "mass": 40.0, "yaw_inertia": 3.0},
}
PROFILE = CommandProfile(
    (
        Segment(3.0, 6.283185307179586, 12.566370614359172),
        Segment(1.0, -4.0, 4.0, ramp=True),
        Segment(2.0, 0.0, 10.0),
        Segment(1.5, -8.0, -8.0, ramp=True),
        Segment(1.0, 0.0, 0.0),
    )
)
STEADY_FIELDS = (
    "vx", "vy", "yaw_rate", "slip_left", "slip_right", "skid", "icr_left_y", "icr_right_y",
    "icr_body_y", "turn_radius", "effective_track_multiplier",
)  # fmt: skip
STEADY_POINTS = ((6.283185307179586, 12.566370614359172), (1.8, 8.2), (-5.0, 5.0), (3.0, 3.0))


def digest(array: np.ndarray) -> str:
    """sha256 of the array's bytes: equal digests mean bit-identical values."""
    return hashlib.sha256(np.ascontiguousarray(array).tobytes()).hexdigest()


FIELDS = ("x", "y", "yaw", "vx", "vy", "yaw_rate", "slip_left", "slip_right", "skid",
          "icr_body_y", "longitudinal_force", "lateral_force", "substeps")  # fmt: skip


def arrays() -> dict[str, np.ndarray]:
    """Every case's trajectory fields, keyed 'case.field'."""
    result: dict[str, np.ndarray] = {}
    for name, values in CASES.items():
        run = simulate(PROFILE, vehicle_model(model_parameters(**values)), tick=0.01)
        result |= {f"{name}.{key}": getattr(run, key) for key in FIELDS}
    return result


def record() -> dict[str, object]:
    """Digests of every case's trajectory, its final state and its steady states."""
    result: dict[str, object] = {}
    for name, values in CASES.items():
        params = model_parameters(**values)
        model = vehicle_model(params)
        run = simulate(PROFILE, model, tick=0.01)
        fields = {key: digest(getattr(run, key)) for key in FIELDS}
        final = [float(value).hex() for value in run.final_state()[:6]]  # pose and twist
        steady = []
        if name in ("paper", "friction_circle", "reduced"):
            for left, right in STEADY_POINTS:
                state = solve_steady_state(left, right, model)
                numbers = [getattr(state, name) for name in STEADY_FIELDS]
                steady.append([float(value).hex() for value in numbers])
        result[name] = {"fields": fields, "final": final, "steady": steady}
    return result


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--arrays":  # the trajectories, for comparison
        np.savez(sys.argv[2], **arrays())  # type: ignore[arg-type]
    json.dump(record(), sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
