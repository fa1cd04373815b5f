"""Waiting in rostests: on the wall clock, because simulated time stands still in lockstep (never rospy.sleep)."""

import time

TIMEOUT = 30.0


def wait_for(predicate, timeout=TIMEOUT):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return False
