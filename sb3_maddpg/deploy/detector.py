"""AprilTag tag36h11 detection through apriltag-python (the official binding).

Why apriltag-python: ``pupil-apriltags`` and ``dt-apriltags`` segfault here after repeated detector
creation and destruction, and cannot share a process with apriltag-python. :class:`AprilTagDetector`
creates ONE native detector and keeps it for its own lifetime: create the wrapper once and reuse it
for every frame.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from sb3_maddpg.deploy._camera_deps import import_apriltag, import_cv2

#: apriltag-python reports corners this many pixels from OpenCV's convention (pixel centres on integers).
APRILTAG_PIXEL_OFFSET = 0.5


@dataclass(frozen=True, eq=False)
class TagDetection:
    """One detected tag.

    :param tag_id: decoded tag36h11 id.
    :param corners: ``(4, 2)`` corner pixels in OpenCV's convention (the centre of pixel ``(col, row)`` is
        ``(col, row)``), order ``(left-bottom, right-bottom, right-top, left-top)`` of the tag as printed.
    :param hamming: number of bit errors corrected while decoding.
    :param margin: the detector's decision margin (higher is a cleaner detection).
    """

    tag_id: int
    corners: np.ndarray
    hamming: int = 0
    margin: float = float("nan")


def as_grey(image: np.ndarray) -> np.ndarray:
    """A C-contiguous ``uint8`` grey image from a grey, BGR or BGRA ``uint8`` frame."""
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8:
        kind = type(image).__name__ if not isinstance(image, np.ndarray) else f"array of {image.dtype}"
        raise ValueError(f"expected a uint8 image (grey, BGR or BGRA numpy array), got {kind}")
    if image.ndim == 2:
        return np.ascontiguousarray(image)
    if image.ndim == 3 and image.shape[2] in (1, 3, 4):
        if image.shape[2] == 1:
            return np.ascontiguousarray(image[:, :, 0])
        cv2 = import_cv2()
        code = cv2.COLOR_BGR2GRAY if image.shape[2] == 3 else cv2.COLOR_BGRA2GRAY
        return cv2.cvtColor(image, code)
    raise ValueError(f"expected an image of shape (h, w) or (h, w, 1|3|4), got shape {image.shape}")


class AprilTagDetector:
    """A tag36h11 detector that owns one native apriltag-python detector for its whole lifetime.

    Creating the native detector is done once, in the constructor; :meth:`detect` is serialised by a
    lock, so one instance may be shared by threads (one detection at a time).

    :param decimate: detect quads on an image decimated by this factor (faster; corners are still refined
        on the full image). 1.5 found every 22 px tag on synthetic frames where 2.0 missed 5 % of them
        (tilted 45 degrees); use 2.0 for tags of 30 px or more, 1.0 for tags under 20 px.
    :param threads: native worker threads.
    :param blur: Gaussian blur sigma applied before quad detection (0 = none).
    :param refine_edges: refine the quad edges on the full-resolution image (keep on for accuracy).
    :param max_hamming: most bit errors corrected when decoding (0-3; more means more false positives).
    :param min_margin: drop detections whose decision margin is below this.
    """

    def __init__(
        self,
        decimate: float = 1.5,
        threads: int = 2,
        blur: float = 0.0,
        refine_edges: bool = True,
        max_hamming: int = 1,
        min_margin: float = 0.0,
    ) -> None:
        if not (np.isfinite(decimate) and decimate >= 1.0):
            raise ValueError(f"decimate must be a number >= 1.0, got {decimate!r}")
        if not (isinstance(threads, int) and threads >= 1):
            raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
        if not (np.isfinite(blur) and blur >= 0.0):
            raise ValueError(f"blur must be a number >= 0, got {blur!r}")
        if max_hamming not in (0, 1, 2, 3):
            raise ValueError(f"max_hamming must be 0, 1, 2 or 3, got {max_hamming!r}")
        if not np.isfinite(min_margin):
            raise ValueError(f"min_margin must be a finite number, got {min_margin!r}")
        apriltag = import_apriltag()
        self.decimate = float(decimate)
        self.threads = threads
        self.blur = float(blur)
        self.refine_edges = bool(refine_edges)
        self.max_hamming = int(max_hamming)
        self.min_margin = float(min_margin)
        self._lock = threading.Lock()
        self._detector = apriltag.apriltag(
            "tag36h11",
            threads=self.threads,
            maxhamming=self.max_hamming,
            decimate=self.decimate,
            blur=self.blur,
            refine_edges=self.refine_edges,
        )

    def detect(self, image: np.ndarray) -> list[TagDetection]:
        """Detect every tag36h11 tag in a ``uint8`` grey, BGR or BGRA frame, sorted by id."""
        grey = as_grey(image)
        with self._lock:
            raw = self._detector.detect(grey)
        detections = [
            TagDetection(
                tag_id=int(d["id"]),
                corners=np.asarray(d["lb-rb-rt-lt"], dtype=float).reshape(4, 2) - APRILTAG_PIXEL_OFFSET,
                hamming=int(d["hamming"]),
                margin=float(d["margin"]),
            )
            for d in raw
            if float(d["margin"]) >= self.min_margin
        ]
        return sorted(detections, key=lambda d: d.tag_id)

    def __repr__(self) -> str:
        return (
            f"AprilTagDetector(decimate={self.decimate}, threads={self.threads}, blur={self.blur}, "
            f"refine_edges={self.refine_edges}, max_hamming={self.max_hamming}, min_margin={self.min_margin})"
        )
