"""Many bricks at once: every brick of every colour in a frame, tracked with identities.

:class:`MultiTracker` (``brickfit.MultiTracker``) over :mod:`brickfit.multi.detect` (one
labelling pass for all colours in C++, splits by layer, gap and cross-section, a box fit per
brick with its covariance) and :mod:`brickfit.multi.tracker` (a filter per brick in the world,
Hungarian association, birth and coasting). docs/multi_tracking.md says how and what it
assumes.
"""

from brickfit.multi.detect import Detection, Detector, MultiConfig
from brickfit.multi.tracker import MultiTracker, Track

__all__ = ["Detection", "Detector", "MultiConfig", "MultiTracker", "Track"]
