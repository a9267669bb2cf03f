"""A real robot run as a rosbag2: the DRIVE Warthog windows of test/resources/drive_warthog.

tools/drive_run_bag.py reads the CSV and writes the bag as real_run_check.py does (its
``checker`` layout: the even steps back to back, /odom in their steady windows only); the
tests name the joints of calibration_helpers.
"""

from __future__ import annotations

from pathlib import Path

from calibration_helpers import JOINTS
from drive_run_bag import DriveWindow, laid_out, read_drive_run
from drive_run_bag import write_drive_bag as write_laid_out

RESOURCES = Path(__file__).resolve().parent / "resources" / "drive_warthog"
GRASS = RESOURCES / "grass.csv.gz"


def drive_windows(path: Path = GRASS) -> list[DriveWindow]:
    """The windows of a DRIVE CSV, in the order recorded."""
    return read_drive_run(path)


def write_drive_bag(path: Path, windows: list[DriveWindow]) -> Path:
    """The even steps of ``windows`` back to back as a bag (MCAP) at 20 Hz, as the checker's."""
    return write_laid_out(path, laid_out(windows, "checker"), JOINTS)
