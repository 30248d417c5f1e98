"""Type stubs of pydq.tasks (sampled tasks for campaigns, docs/campaigns.md)."""

from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

from . import Scenario

Path = Union[str, PathLike[str]]
Interval = Union[float, Tuple[float, float]]

class Task:
    kind: str  # "configuration", "circle" or "point_to_point"
    overrides: dict[str, Any]  # for Scenario.with_overrides
    parameters: dict[str, Union[float, int, str]]  # a flat row of a results table
    path: Tuple[Tuple[float, ...], ...]  # Γ the IK reached at each checked point
    def __init__(
        self,
        kind: str,
        overrides: dict[str, Any],
        parameters: dict[str, Union[float, int, str]],
        path: Tuple[Tuple[float, ...], ...] = (),
    ) -> None: ...
    def apply(self, scenario: Union[Scenario, Path]) -> Scenario: ...

def configurations(
    scenario: Union[Scenario, Path],
    count: int,
    seed: int = 0,
    *,
    joints: Optional[Sequence[str]] = None,
    ranges: Optional[Mapping[str, Tuple[float, float]]] = None,
    min_sigma: float = 0.05,
    max_attempts: int = 200,
) -> list[Task]: ...
def circles(
    scenario: Union[Scenario, Path],
    count: int,
    seed: int = 0,
    *,
    radius: Interval = (0.05, 0.2),
    rate: Interval = (0.1, 0.4),
    both_directions: bool = True,
    joints: Optional[Sequence[str]] = None,
    ranges: Optional[Mapping[str, Tuple[float, float]]] = None,
    min_sigma: float = 0.05,
    min_sigma_path: Optional[float] = None,
    points: int = 8,
    max_attempts: int = 200,
) -> list[Task]: ...
def point_to_point(
    scenario: Union[Scenario, Path],
    count: int,
    seed: int = 0,
    *,
    distance: Interval = (0.05, 0.2),
    start: Interval = 1.0,
    duration: Interval = (2.0, 6.0),
    joints: Optional[Sequence[str]] = None,
    ranges: Optional[Mapping[str, Tuple[float, float]]] = None,
    min_sigma: float = 0.05,
    min_sigma_path: Optional[float] = None,
    points: int = 4,
    max_attempts: int = 200,
) -> list[Task]: ...
