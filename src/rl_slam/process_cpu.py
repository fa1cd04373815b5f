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
    """CPU seconds that processes spend from the meter's creation to seconds(), by name: one found only then
    (started later, or restarted under another pid) counts all its CPU time, one that ended on the way none."""

    def __init__(self, pids: Mapping[str, int]) -> None:
        self._start = {name: (pid, process_cpu_seconds(pid)) for name, pid in pids.items()}

    def seconds(self, pids: Mapping[str, int]) -> Dict[str, float]:
        spent = {}
        for name, pid in pids.items():
            now = process_cpu_seconds(pid)
            if now is None:
                continue
            start_pid, start = self._start.get(name, (None, None))
            spent[name] = round(now - (start if start_pid == pid and start is not None else 0.0), 1)
        return spent
