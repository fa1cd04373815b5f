"""pybullet without its console lines, and a headless physics server of one's own.

pybullet writes into the output of every node and command that makes a simulator: its build time to stderr when the
module is imported, and the parsed arguments ("argv[0]=") to stdout at every connection given an `options` string
(which pybullet_utils.BulletClient always passes, empty by default)."""

from __future__ import annotations

import ctypes
import functools
import os
import sys
import weakref
from types import BuiltinFunctionType, ModuleType


def _import_without_banner() -> ModuleType:
    try:
        saved_stderr = os.dup(2)
    except OSError:  # no stderr to keep clean
        import pybullet
        return pybullet
    sys.stderr.flush()
    try:
        with open(os.devnull, "wb") as devnull:
            os.dup2(devnull.fileno(), 2)
            try:
                import pybullet
            finally:
                ctypes.CDLL(None).fflush(None)  # anything C buffered goes to devnull, not to the restored stderr
                os.dup2(saved_stderr, 2)
    finally:
        os.close(saved_stderr)
    return pybullet


pybullet = _import_without_banner()


class DirectClient:
    """A headless physics server; pybullet's functions called as its methods act on it."""

    def __init__(self) -> None:
        self.id = pybullet.connect(pybullet.DIRECT)
        if self.id < 0:
            raise RuntimeError("pybullet could not start a physics server")
        # Once the client is collected, or at interpreter exit while pybullet is still whole (a __del__ could run
        # after Python 3.13 had torn the module down, and printed an error at the end of a training script).
        self._finalizer = weakref.finalize(self, _disconnect_in, os.getpid(), self.id)

    def __getattr__(self, name: str):
        function = getattr(pybullet, name)
        if isinstance(function, BuiltinFunctionType):
            return functools.partial(function, physicsClientId=self.id)
        return function

    def disconnect(self) -> None:
        if self.id >= 0:
            self._finalizer.detach()
            pybullet.disconnect(physicsClientId=self.id)
            self.id = -1


def _disconnect_in(pid: int, client_id: int) -> None:
    if os.getpid() == pid:  # a forked child's copy must not end its parent's server
        try:
            pybullet.disconnect(physicsClientId=client_id)
        except pybullet.error:  # already gone
            pass
