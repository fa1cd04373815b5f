"""The ROS graph's nodes as processes: which of them run on this machine, under which pid."""

from __future__ import annotations

import xmlrpc.client
from typing import Dict
from urllib.parse import urlparse

import rosgraph
import rosgraph.network
import rosnode
import rospy


def local_node_pids() -> Dict[str, int]:
    """The pid of every node of the graph that runs on this machine (its getPid), by name without the leading
    slash, for the CPU time each spends; nodes on other machines and nodes that do not answer are left out, with
    a warning."""
    caller = rospy.get_name()
    pids = {}
    try:
        master = rosgraph.Master(caller)
        names = rosnode.get_node_names()
    except (rosnode.ROSNodeIOException, rosgraph.MasterException, OSError) as exc:
        rospy.logwarn("%s: no node list from the master (%s): no CPU time per node", caller, exc)
        return pids
    for name in names:
        try:
            uri = rosnode.get_api_uri(master, name, skip_cache=True)
            if uri and rosgraph.network.is_local_address(urlparse(uri).hostname):
                code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(caller)
                if code == 1:
                    pids[name.lstrip("/")] = pid
        except (rosgraph.MasterException, OSError, xmlrpc.client.Error) as exc:
            rospy.logwarn("%s: no pid from node %s (%s): its CPU time is left out", caller, name, exc)
    return pids
