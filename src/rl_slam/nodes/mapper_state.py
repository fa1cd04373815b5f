"""mapper_state: saves the running mapper's filter to a file, or gives it one back (slam_toolbox's serialize and
deserialize, for this mapper).

    rosrun rl_slam mapper_state save FILE [--mapper mapper]
    rosrun rl_slam mapper_state load FILE [--mapper mapper]

`save` writes what mapper_node's ~get_state gives (the whole filter: every particle's map, pose, weights and
trajectory), atomically; `load` hands the filter in FILE to ~set_state, which keeps the node's parameters and goes on
mapping in the loaded map (send an initial pose if the robot moved meanwhile). FILE: what `save` wrote, a ROS-free
run's live map (NavEnv.save_state, RbpfMap.save_state), or a training checkpoint (train.launch's or a ROS-free run's
checkpoint.pt: the map it trained on). Exits 1 with one line saying why for a missing master or mapper, an unreadable
file, a file with no map in it, or a state the mapper refuses.
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path

import rosgraph
import rospy

from rl_slam.atomic_file import write_atomically
from rl_slam.env.rbpf_map import MapperLibraryError, RbpfMap, load_library
from rl_slam.nodes.start import init_node
from rl_slam.srv import GetMapperState, SetMapperState

SERVICE_WAIT_S = 5.0


class MapperStateError(RuntimeError):
    pass


def save(mapper: str, path: Path) -> str:
    response = _call(f"{mapper}/get_state", GetMapperState)
    if not response.success:
        raise MapperStateError(f"{mapper}/get_state failed: {response.message}")
    write_atomically(path, lambda stream: stream.write(response.state))
    return f"{len(response.state):,} bytes written to {path}"


def load(mapper: str, path: Path) -> str:
    response = _call(f"{mapper}/set_state", SetMapperState, state=filter_in(path))
    if not response.success:
        raise MapperStateError(f"{mapper}/set_state refused {path}: {response.message}")
    return f"{path}: {response.message}"


def filter_in(path: Path) -> bytes:
    """The filter alone, as ~set_state takes it, in what `save` wrote, in a ROS-free run's map or in a checkpoint."""
    try:
        load_library()  # a missing library is not the file's fault
    except MapperLibraryError as exc:
        raise MapperStateError(str(exc)) from None
    if _is_checkpoint(path):
        from rl_slam.agent.ddpg import CheckpointError, checkpoint_environment_state, load_checkpoint  # torch

        try:
            state = checkpoint_environment_state(load_checkpoint(path))
        except CheckpointError as exc:
            raise MapperStateError(str(exc)) from None
        if state is None:
            raise MapperStateError(f"{path}: a checkpoint without a map (its run trained on the true map or none)")
        refusal = "the checkpoint's map is not a mapper's state"
    else:
        state = path.read_bytes()
        refusal = "not a mapper's state, a ROS-free run's map or a checkpoint"
    try:
        return RbpfMap.filter_state(state)
    except MapperLibraryError as exc:
        raise MapperStateError(f"{path}: {refusal} ({exc})") from None


def _is_checkpoint(path: Path) -> bool:
    """torch.save writes a zip archive with a data.pkl; np.savez (a ROS-free run's map) one without. Reads the
    archive's directory alone: a checkpoint, replay buffer and all, is read once, by load_checkpoint."""
    try:
        with zipfile.ZipFile(path) as archive:
            return any(name.endswith("/data.pkl") for name in archive.namelist())
    except zipfile.BadZipFile:
        return False


def _call(name: str, kind, **request):
    try:
        rospy.wait_for_service(name, timeout=SERVICE_WAIT_S)
        return rospy.ServiceProxy(name, kind)(**request)
    except rospy.ROSException as exc:  # no such service, or the call failed
        raise MapperStateError(f"{name}: {exc}") from None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("action", choices=("save", "load"))
    parser.add_argument("file", type=Path)
    parser.add_argument("--mapper", default="mapper", help="the mapper's node name")
    args = parser.parse_args(rospy.myargv()[1:])
    if not rosgraph.is_master_online():
        print(f"mapper_state: no ROS master at {rosgraph.get_master_uri()}", file=sys.stderr)
        return 1
    init_node("mapper_state", anonymous=True, disable_signals=True)
    try:
        print("mapper_state: " + (save if args.action == "save" else load)(args.mapper, args.file))
    except (MapperStateError, OSError) as exc:
        print(f"mapper_state: {exc}", file=sys.stderr)
        return 1
    return 0
