"""Where the package's data folders (worlds/, config/) are: in the source tree (devel space, tests), else in the
installed package (catkin install space)."""

from __future__ import annotations

from pathlib import Path


def shipped_dir(name: str) -> Path:
    source_tree = Path(__file__).resolve().parents[2] / name
    if source_tree.is_dir():
        return source_tree
    try:
        import rospkg  # a plain library (no master); only an installed package needs it

        return Path(rospkg.RosPack().get_path("rl_slam")) / name
    except Exception:  # rospkg missing or the package not on ROS_PACKAGE_PATH: report the source path
        return source_tree
