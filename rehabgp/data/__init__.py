"""Recordings and their files: the in-memory :class:`Recording`, the Kinect and Move formats, and
:func:`load_recording`, which reads every registered format (the sensor plugins' and the robots')."""
from rehabgp.data.recording import Recording
from rehabgp.data.repair import RepairReport, missing_mask, repair_gaps
from rehabgp.data.filenames import parse_keraal_name
from rehabgp.data.kinect import load_kinect, parse_kinect_frame, parse_kinect_line, save_kinect
from rehabgp.data.move import load_move, save_move
from rehabgp.data.anvil import AnvilAnnotation, AnvilElement, load_anvil
from rehabgp.data.loaders import detect_modality, load_recording
from rehabgp.data.datasets import PairedSequence, SyntheticSource, training_arrays
from rehabgp.data.pairing import align_pair
from rehabgp.data.manifest import ManifestSource
from rehabgp.data.keraal import KeraalSource

__all__ = [
    "Recording", "RepairReport", "missing_mask", "repair_gaps",
    "parse_keraal_name",
    "load_kinect", "save_kinect", "parse_kinect_line", "parse_kinect_frame",
    "load_move", "save_move",
    "AnvilAnnotation", "AnvilElement", "load_anvil",
    "load_recording", "detect_modality",
    "PairedSequence", "SyntheticSource", "training_arrays", "align_pair", "ManifestSource", "KeraalSource",
]
