"""Per-episode records and the summary the paper's tables report."""

from __future__ import annotations

import csv
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, Dict, Optional, Sequence, Union

import numpy as np

OUTCOMES = ("reached", "collided", "timed_out")


@dataclass(frozen=True)
class EpisodeRecord:
    index: int
    """Position of the episode's pair in the target list."""
    outcome: str
    """One of OUTCOMES."""
    actions: int
    """Actions executed (one per 0.1 s control period)."""
    path_length_m: float
    """Length (m) of the true trajectory."""
    time_s: float
    """Simulated duration (s): actions x control period."""
    min_clearance_m: float
    """Smallest distance (m) from the robot's circumscribed circle to an obstacle over the episode; negative where
    the circle overlapped one (the rectangular footprint may still have been clear)."""

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {', '.join(OUTCOMES)}, got {self.outcome!r}")


def summarise(records: Sequence[EpisodeRecord]) -> Dict[str, Any]:
    """success_ratio, collisions, timeouts and episodes over all records; actions_mean, actions_std (population
    std) and path_length_mean (m) over the successful ones only, as the paper's tables, None when none succeeded."""
    if not records:
        raise ValueError("summarise() needs at least one episode record")
    reached = [r for r in records if r.outcome == "reached"]
    actions = np.array([r.actions for r in reached], dtype=float)
    return {"episodes": len(records),
            "success_ratio": len(reached) / len(records),
            "collisions": sum(r.outcome == "collided" for r in records),
            "timeouts": sum(r.outcome == "timed_out" for r in records),
            "actions_mean": _mean_or_none(actions),
            "actions_std": float(np.std(actions)) if reached else None,
            "path_length_mean": _mean_or_none(np.array([r.path_length_m for r in reached]))}


def write_episodes_csv(path: Union[str, Path], records: Sequence[EpisodeRecord]) -> None:
    """One row per record, columns named as EpisodeRecord's fields."""
    columns = [f.name for f in fields(EpisodeRecord)]
    with Path(path).open("w", newline="") as stream:
        writer = csv.DictWriter(stream, columns)
        writer.writeheader()
        writer.writerows(asdict(r) for r in records)


def _mean_or_none(values: np.ndarray) -> Optional[float]:
    return float(np.mean(values)) if len(values) else None
