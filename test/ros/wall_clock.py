"""Waiting in rostests: on the wall clock, because simulated time stands still in lockstep (never rospy.sleep)."""

import time

TIMEOUT = 30.0
# For a test's first messages: a rospy subscriber counts a connection before it is made, and a failed connect is
# retried after 1, 2, 4... s, so a message sent once the count is up can still be lost for 16 s and more.
WARM_UP_TIMEOUT = 90.0


def wait_for(predicate, timeout=TIMEOUT):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return False


def repeat_until(predicate, action, timeout=WARM_UP_TIMEOUT, period=0.2):
    """Calls action() every `period` seconds until predicate() holds; whether it did within the timeout."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() >= deadline:
            return False
        action()
        time.sleep(period)
    return True
