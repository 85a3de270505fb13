"""Plug-in Gait's kinematic model: segment frames from markers and the 26 angle outputs.

numpy only (it also runs inside Blender). Lengths in metres, offsets in
radians, angles written in degrees as Vicon Nexus writes them.
"""

from .measurements import Measured, Measurements, SideMeasurements, subject_measurements
from .model import PigAngles, PigOptions, Segments, pig_angles, pig_segments, recording_markers
from .outputs import LABELS, OUTPUTS
from .subject_file import SubjectFile, mapping_subject, read_subject_file

__all__ = [
    "LABELS", "OUTPUTS", "Measured", "Measurements", "PigAngles", "PigOptions", "Segments",
    "SideMeasurements", "SubjectFile", "mapping_subject", "pig_angles", "pig_segments",
    "read_subject_file", "recording_markers", "subject_measurements",
]
