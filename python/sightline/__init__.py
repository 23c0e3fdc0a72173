"""sightline: visibility-aware motion planning for a robot-mounted camera.

Occlusion boundaries, roadmaps, the visibility planners of Baumann (2009) and scene building
from scans, from Python. Lengths are metres, angles radians; points are (N, 3) numpy arrays,
configurations 1-D arrays, poses 4x4 arrays. Errors are ``sightline.InputError`` (a
``ValueError``) and ``sightline.FileError`` (an ``InputError``) carrying the messages the
``sightline`` command line prints. Long calls (scene and roadmap builds, edge weighting,
planning) release the GIL and stop with ``KeyboardInterrupt`` on Ctrl-C.

    import sightline as sl
    robot = sl.load_robot("crs_a465.urdf", "mount.yaml")
    boundary = sl.OcclusionBoundary([sl.Occluder("panel", sl.read_mesh("panel.ply").mesh)],
                                    targets=[0.02, 0.01, 1.8])
    boundary.visible(points)          # (N,) bool
"""

from ._sightline import *  # noqa: F401,F403

__version__ = "0.1.0"
