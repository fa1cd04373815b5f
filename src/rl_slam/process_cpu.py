"""CPU time of processes, from Linux's /proc: where a run's time goes, process by process; and which CPU it ran on."""

from __future__ import annotations

import os
from typing import Dict, Mapping, Optional, Sequence

# The vector extensions that set a learner's speed: one update of the default agent took 15.6-17.1 ms on an Intel CPU
# with AMX, 23.3 and 37.7 ms on two AMD EPYC machines with AVX2 alone (README "Matrix products in bfloat16",
# results/2026-12-24_train_launch_standard_run3/).
_SPEED_FLAGS = ("avx2", "avx512f", "avx512_bf16", "amx_tile")
_ARM_SPEED_FLAGS = ("asimd", "sve", "bf16", "i8mm")  # their counterparts on a 64-bit ARM CPU


def cpu_model(cpuinfo: str = "/proc/cpuinfo") -> str:
    """The CPU as a run's timings need it named, e.g. "AMD EPYC (family 23, model 1; avx2)": its name, family and
    model, and which of _SPEED_FLAGS it has; on a 64-bit ARM CPU, which has no name there, its implementer and part
    codes and which of _ARM_SPEED_FLAGS it has; "unknown CPU" where there is no such file."""
    try:
        with open(cpuinfo) as stream:
            first_cpu = stream.read().split("\n\n", 1)[0]
    except OSError:
        return "unknown CPU"
    fields = {}
    for line in first_cpu.splitlines():
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    if "model name" not in fields and "CPU implementer" in fields:
        return (f"ARM CPU (implementer {fields['CPU implementer']}, part {fields.get('CPU part', '?')}; "
                f"{_which(fields.get('Features', ''), _ARM_SPEED_FLAGS)})")
    return (f"{fields.get('model name', 'unknown CPU')} (family {fields.get('cpu family', '?')}, "
            f"model {fields.get('model', '?')}; {_which(fields.get('flags', ''), _SPEED_FLAGS)})")


def _which(flags: str, wanted: Sequence[str]) -> str:
    """Those of `wanted` that the space-separated `flags` list, in `wanted`'s order."""
    present = set(flags.split())
    return ", ".join(flag for flag in wanted if flag in present) or "none of " + ", ".join(wanted)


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
