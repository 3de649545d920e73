"""Lazy imports of the optional ``[camera]`` dependencies (OpenCV and apriltag-python).

The tracking modules import these only when a function that needs them runs, so that
``import sb3_maddpg.deploy.tracking`` works on a machine without the extra.
"""

from __future__ import annotations

from types import ModuleType

_EXTRA_HINT = "install the camera extra: pip install sb3-maddpg[camera]"


def import_cv2() -> ModuleType:
    """Return the ``cv2`` module, or raise an ``ImportError`` that names the ``[camera]`` extra."""
    try:
        import cv2
    except ImportError as exc:
        raise ImportError(f"camera tracking needs OpenCV (module cv2), which is missing: {_EXTRA_HINT}") from exc
    return cv2


def import_aruco() -> ModuleType:
    """Return ``cv2.aruco``, or raise an ``ImportError`` that names the ``[camera]`` extra."""
    cv2 = import_cv2()
    if not hasattr(cv2, "aruco"):
        raise ImportError(
            f"this OpenCV build ({cv2.__version__}) has no cv2.aruco module (needed for tag36h11 images "
            f"and the 'aruco' detector backend): {_EXTRA_HINT}"
        )
    return cv2.aruco


def import_apriltag() -> ModuleType:
    """Return the ``apriltag`` module of apriltag-python, or raise an ``ImportError`` naming the extra."""
    try:
        import apriltag
    except ImportError as exc:
        raise ImportError(
            f"the 'apriltag' detector backend needs apriltag-python (module apriltag), which is missing: "
            f"{_EXTRA_HINT} (or pass backend='aruco' to use OpenCV's detector)"
        ) from exc
    if not hasattr(apriltag, "apriltag"):
        raise ImportError(
            f"the module 'apriltag' found at {getattr(apriltag, '__file__', '?')} is not apriltag-python "
            f"(it has no apriltag.apriltag class; another AprilTag package may shadow it): {_EXTRA_HINT}"
        )
    return apriltag
