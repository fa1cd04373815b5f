"""CPU time per process from /proc, for train.launch's summary.json `cpu_s`; the CPU's name, for its `cpu`."""

import os
import subprocess
import sys
import time

import pytest

from rl_slam.process_cpu import CpuMeter, cpu_model, process_cpu_seconds

needs_proc = pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="no /proc")


@needs_proc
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


@needs_proc
def test_no_such_process_is_none():
    assert process_cpu_seconds(2 ** 22 + 1) is None  # above the kernel's largest pid
    assert process_cpu_seconds(os.getpid()) > 0.0


def _cpuinfo(tmp_path, name, family, model, flags):
    block = (f"processor\t: {{n}}\nvendor_id\t: X\ncpu family\t: {family}\nmodel\t\t: {model}\n"
             f"model name\t: {name}\nflags\t\t: {flags}\n")
    path = tmp_path / "cpuinfo"
    path.write_text("\n".join(block.format(n=n) for n in range(2)))
    return str(path)


def test_the_cpu_is_named_with_the_vector_extensions_that_set_a_learners_speed(tmp_path):
    amd = _cpuinfo(tmp_path, "AMD EPYC", 23, 1, "fpu sse2 avx fma avx2 sha_ni")
    assert cpu_model(amd) == "AMD EPYC (family 23, model 1; avx2)"
    intel = _cpuinfo(tmp_path, "Intel(R) Xeon(R) Platinum 8480+", 6, 143,
                     "avx2 avx512f avx512bw avx512_bf16 amx_bf16 amx_tile")
    assert cpu_model(intel) == ("Intel(R) Xeon(R) Platinum 8480+ (family 6, model 143; "
                                "avx2, avx512f, avx512_bf16, amx_tile)")
    old = _cpuinfo(tmp_path, "Old", 6, 15, "fpu sse2")
    assert cpu_model(old).endswith("; none of avx2, avx512f, avx512_bf16, amx_tile)")
    assert cpu_model(str(tmp_path / "missing")) == "unknown CPU"


def test_an_arm_cpu_is_named_by_its_implementer_and_part(tmp_path):
    block = ("processor\t: {n}\nBogoMIPS\t: 50.00\nFeatures\t: fp asimd evtstrm aes crc32 atomics bf16 i8mm\n"
             "CPU implementer\t: 0x41\nCPU architecture: 8\nCPU variant\t: 0x1\nCPU part\t: 0xd0c\n")
    path = tmp_path / "cpuinfo"
    path.write_text("\n".join(block.format(n=n) for n in range(2)))  # an aarch64 machine's fields
    assert cpu_model(str(path)) == "ARM CPU (implementer 0x41, part 0xd0c; asimd, bf16, i8mm)"
