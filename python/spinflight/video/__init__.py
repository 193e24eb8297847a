"""Optical tracking from video: ball positions (``track``) and spin rates (``spin``).

Importing this package does not need OpenCV; the functions that read or write video import it
when called and, without it, say how to install it: ``pip install "spinflight[video]"``.
"""

from __future__ import annotations

from .calibration import (
    Calibration,
    CalibrationError,
    HomographyCalibration,
    ScaleCalibration,
    homography_calibration,
    scale_calibration,
)
from .detection import (
    INSTALL_HINT,
    TENNIS_HUE,
    BallDetector,
    Detection,
    DetectorSettings,
    NoBallError,
    VideoError,
    VideoInfo,
    open_video,
    require_cv2,
)
from .spin import MarkerSettings, SpinResult, measure_spin, rotation_rate
from .track import TrackResult, draw_preview, reject_outliers, track_video

__all__ = [
    "INSTALL_HINT",
    "TENNIS_HUE",
    "BallDetector",
    "Calibration",
    "CalibrationError",
    "Detection",
    "DetectorSettings",
    "HomographyCalibration",
    "MarkerSettings",
    "NoBallError",
    "ScaleCalibration",
    "SpinResult",
    "TrackResult",
    "VideoError",
    "VideoInfo",
    "draw_preview",
    "homography_calibration",
    "measure_spin",
    "open_video",
    "reject_outliers",
    "require_cv2",
    "rotation_rate",
    "scale_calibration",
    "track_video",
]
