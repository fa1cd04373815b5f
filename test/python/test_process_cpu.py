"""CPU time per process from /proc, for train.launch's summary.json `cpu_s`."""

import os
import subprocess
import sys
import time

import pytest

from rl_slam.process_cpu import CpuMeter, process_cpu_seconds

pytestmark = pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="no /proc")


def test_a_waited_child_counts_with_its_parent_and_a_process_met_only_at_the_end_counts_whole():
    busy = "import time\nend = time.process_time() + 0.5\nwhile time.process_time() < end: pass\n"
    parent = subprocess.Popen([sys.executable, "-c", f"import subprocess, sys\n"
                               f"subprocess.run([sys.executable, '-c', {busy!r}])\n"
                               f"input()\n"], stdin=subprocess.PIPE)
    gone = 2 ** 22 + 1  # above the kernel's largest pid
    meter = CpuMeter({"parent": parent.pid, "gone": gone, "restarted": os.getpid()})
    later = subprocess.Popen([sys.executable, "-c", busy + "input()\n"], stdin=subprocess.PIPE)
    processes = {"parent": parent.pid, "gone": gone, "restarted": later.pid, "later": later.pid}
    try:
        deadline = time.monotonic() + 60
        while min(meter.seconds(processes).get(name, 0.0) for name in ("parent", "later")) < 0.5:
            assert time.monotonic() < deadline, meter.seconds(processes)
            time.sleep(0.05)
        spent = meter.seconds(processes)
    finally:
        parent.communicate(b"\n", timeout=60)
        later.communicate(b"\n", timeout=60)
    assert 0.5 <= spent["parent"] < 5.0  # the child's half second, once the parent has waited for it
    assert "gone" not in spent
    assert spent["later"] >= 0.5 and abs(spent["restarted"] - spent["later"]) <= 0.1  # another pid: all its time


def test_no_such_process_is_none():
    assert process_cpu_seconds(2 ** 22 + 1) is None  # above the kernel's largest pid
    assert process_cpu_seconds(os.getpid()) > 0.0
