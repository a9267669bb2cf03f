"""Calibration: fit the model to a recorded run (numpy and scipy; no ROS, bags or plots).

- :mod:`~skidsteer_sim.calibration.recording`: the streams on the wheels' clock, segments of
  constant command, the reference's windows, the held-out split;
- :mod:`~skidsteer_sim.calibration.fitting`: the two least-squares problems (ground, drive);
- :mod:`~skidsteer_sim.calibration.workflow`: the whole calibration in one pass (selection,
  evidence, fits, the held-out check, scores).

The bag part reads the streams (:func:`skidsteer_sim.bag.streams.read_streams`); the
``skidsteer_sim_calibrate`` tool prints, writes and draws the outcome.
"""

from skidsteer_sim.calibration.fitting import (
    DEFAULT_GROUND,
    GROUND_PARAMETERS,
    POWERTRAIN_PARAMETERS,
    CalibrationError,
    FitOutcome,
)
from skidsteer_sim.calibration.recording import (
    Recording,
    Segment,
    Streams,
    Window,
    recording_of,
    segments_of,
    windows_of,
)
from skidsteer_sim.calibration.workflow import (
    FITTABLE,
    PREDICTORS,
    Calibration,
    Request,
    Scores,
    calibrate,
)

__all__ = [
    "DEFAULT_GROUND",
    "FITTABLE",
    "GROUND_PARAMETERS",
    "POWERTRAIN_PARAMETERS",
    "PREDICTORS",
    "Calibration",
    "CalibrationError",
    "FitOutcome",
    "Recording",
    "Request",
    "Scores",
    "Segment",
    "Streams",
    "Window",
    "calibrate",
    "recording_of",
    "segments_of",
    "windows_of",
]
