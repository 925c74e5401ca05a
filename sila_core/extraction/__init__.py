"""Motion extraction from RGB video and images (MediaPipe Hands, behind `mediapipe_hands`).

Importing this package does not import mediapipe; the first detection does.
"""

from sila_core.extraction.angles import angles_from_landmarks, skeleton_from_angles
from sila_core.extraction.pipeline import (
    ExtractionConfig,
    ExtractionResult,
    check_output_path,
    extract,
    extract_images,
    extract_video,
)
from sila_core.extraction.smoothing import OneEuroConfig, TrimConfig

__all__ = [
    "ExtractionConfig",
    "ExtractionResult",
    "OneEuroConfig",
    "TrimConfig",
    "angles_from_landmarks",
    "check_output_path",
    "extract",
    "extract_images",
    "extract_video",
    "skeleton_from_angles",
]
