"""How a navigation step ended; the values are those of rl_slam/EpisodeStatus. No dependencies, so that the
reward core can use it without the simulator."""

import enum


class Outcome(enum.IntEnum):
    RUNNING = 0
    REACHED = 1
    """Within goal_tolerance of the goal (the paper's d_min)."""
    COLLIDED = 2
    """Touched a wall or an obstacle: a terminal state."""
    TIMED_OUT = 3
    """max_steps executed without reaching or colliding: a truncation, not a terminal state."""
