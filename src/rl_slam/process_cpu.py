"""CPU time of processes, from Linux's /proc: where a run's time goes, process by process."""

from __future__ import annotations

import os
from typing import Dict, Mapping, Optional


def process_cpu_seconds(pid: int) -> Optional[float]:
    """User and system CPU seconds of process `pid`, with those of the children it has waited for (a closed worker
    pool's), or None where this machine has no such process (it ended, it runs elsewhere, or no /proc)."""
    try:
        with open(f"/proc/{pid}/stat") as stream:
            stat = stream.read()
    except OSError:
        return None
    # The command name (field 2) is in parentheses and may hold spaces and parentheses: fields count from its end.
    fields = stat[stat.rindex(")") + 2:].split()
    user, system, children_user, children_system = (int(value) for value in fields[11:15])
    return (user + system + children_user + children_system) / os.sysconf("SC_CLK_TCK")


class CpuMeter:
    """CPU seconds that named processes spend from its creation to seconds(); a process that ended on the way (or
    was never found) is left out."""

    def __init__(self, pids: Mapping[str, int]) -> None:
        self._pids = dict(pids)
        self._start = {name: process_cpu_seconds(pid) for name, pid in self._pids.items()}

    def seconds(self) -> Dict[str, float]:
        spent = {}
        for name, pid in self._pids.items():
            now, start = process_cpu_seconds(pid), self._start[name]
            if now is not None and start is not None and now >= start:
                spent[name] = round(now - start, 1)
        return spent
