"""Recordings in: ROS 1 bags, ROS 2 bags (sqlite3, MCAP) and MCAP files read with ``rosbags``
(pure Python, no ROS needed), and folders in the TUM RGB-D layout; ``brickfit track`` runs the
trackers over them and writes standard trajectories (docs/recordings.md)."""

from brickfit.recordings.readers import RecordingError, Recording, open_recording

__all__ = ["Recording", "RecordingError", "open_recording"]
