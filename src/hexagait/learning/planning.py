"""The planner's and the search's settings: the ``[planner]`` table of a run's configuration.

Every number the search planner (``hexagait.analysis.planner``) and the
cycle search it runs (``hexagait.analysis.optimum``) decide by lives here,
so that a run's ``config.toml`` records it and ``--set planner.physics_draws=32``
reaches it. The defaults are the values docs/results.md measured.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Annotated

import numpy as np

from hexagait.fields import Field, check_fields, check_table

PLANNERS = ("none", "search", "auto")
"""What a finished run does after learning (``hexagait.analysis.planner``): nothing, the
search, or (``auto``, the default preset's) the search where a leg is broken."""


@dataclass(frozen=True)
class SearchSettings:
    """How the cycle search refines its best cycles (``hexagait.analysis.optimum``).

    Attributes
    ----------
    refine_rounds:
        Searches at most for a cycle whose walk agrees with its prediction
        (each costs a walk).
    straight_refine_rounds:
        The same for the straight weight, which goes on past a walk that
        agrees but is slower than a straight walk before it: with R1 missing
        the fastest straight cycle it walks is found in round 37
        (docs/results.md).
    agreement:
        A walk agrees with its cycle's prediction when their speeds differ by
        at most this share.
    turn_prices, turn_price_range_m_per_deg:
        The straight search's prices of a degree of turn, each sign, in metres
        of progress: ``turn_prices`` spaced geometrically over the range (a
        transition advances about 0.03 m and turns a few tenths of a degree).
    """

    refine_rounds: Annotated[int, Field(ge=1, le=1000)] = 20
    straight_refine_rounds: Annotated[int, Field(ge=1, le=1000)] = 40
    agreement: Annotated[float, Field(gt=0.0, le=1.0)] = 0.10
    turn_prices: Annotated[int, Field(ge=1, le=1000)] = 16
    turn_price_range_m_per_deg: tuple[
        Annotated[float, Field(gt=0.0)], Annotated[float, Field(gt=0.0)]
    ] = (1e-4, 1e-1)

    def __post_init__(self) -> None:
        check_fields(self)
        low, high = self.turn_price_range_m_per_deg
        if low > high:
            raise ValueError(
                f"planner.search.turn_price_range_m_per_deg runs low to high, got {low}, {high}"
            )

    @property
    def turn_prices_m_per_deg(self) -> np.ndarray:
        """The straight search's prices of a degree of turn, smallest first."""
        return np.geomspace(*self.turn_price_range_m_per_deg, self.turn_prices)

    def rounds(self, weight: str) -> int:
        """Searches at most for a weight's cycle."""
        return self.straight_refine_rounds if weight == "straight" else self.refine_rounds


@dataclass(frozen=True)
class PlannerConfig:
    """What a finished run does after learning, and the numbers the planner decides by.

    Attributes
    ----------
    kind:
        ``search``: once learned, the run also searches its space and keeps
        the search's gait where it walks straighter or better rewarded;
        ``none``: the learned gait as it is; ``auto``: the search where a leg
        is broken, where the learner alone crawls (0.018 of the tripod's speed
        with L3 missing, against the search's 0.366), and nothing on a healthy
        robot, where it learns the tripod.
    way_turn_cost:
        Cost of a degree of turn on the way onto a cycle, against 1 for each
        transition: the least turning of the shortest ways (a way turns far
        less than 1000 deg).
    drift_deg_per_trim:
        Heading drift over an evaluation's 120 transitions that a trim of 1
        takes off, about: with L1 stuck in front the learned gait drifts
        +37.3, +19.1 and +4.5 deg at trims 0, -0.05 and -0.1 (docs/results.md).
    trim_shares:
        Shares of the cancelling trim the planner tries, smallest first.
    trim_step:
        Trims are multiples of this.
    secant_walks:
        Walks of a turning candidate's own policy at other trims.
    physics_draws:
        Physics variations each straight candidate of a domain-randomised run
        walks under.
    physics_seed:
        Seed of those draws: the same for every candidate and run, so that
        candidates meet the same physics.
    free_frame:
        Also search and learn the robot, and a robot that is not its own mirror
        image its mirror image, in the free gait's frame (the state last commanded,
        feet placed off sensed holes; its learners ``TrainConfig.in_free_frame``)
        and weigh their gaits beside the others, walked in that frame: there the
        state holds the pose, and with L3 missing the search's gait walks 0.517 of
        the tripod where the search as sensed walks 0.366 (docs/results.md).
    search:
        How the search refines its cycles (:class:`SearchSettings`).
    """

    kind: str = "none"
    way_turn_cost: Annotated[float, Field(ge=0.0)] = 1e-3
    drift_deg_per_trim: Annotated[float, Field(gt=0.0)] = 360.0
    trim_shares: tuple[Annotated[float, Field(gt=0.0)], ...] = (0.5, 1.0, 1.5)
    trim_step: Annotated[float, Field(gt=0.0, le=1.0)] = 0.01
    secant_walks: Annotated[int, Field(ge=0, le=100)] = 3
    physics_draws: Annotated[int, Field(ge=1, le=10_000)] = 16
    physics_seed: Annotated[int, Field(ge=0, lt=2**63)] = 2027
    free_frame: bool = False
    search: SearchSettings = field(default_factory=SearchSettings)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.kind not in PLANNERS:
            raise ValueError(f"unknown planner {self.kind!r}; one of {', '.join(PLANNERS)}")

    def to_dict(self) -> dict[str, object]:
        """Plain tables for ``config.toml``."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, object], where: str = "planner.") -> PlannerConfig:
        """Read the table :meth:`to_dict` writes, naming any unknown or wrong key."""
        table = dict(data)
        search = table.pop("search", {})
        if not isinstance(search, Mapping):
            raise ValueError(f"{where}search is a table of settings, got {search!r}")
        search = {k: tuple(v) if isinstance(v, list) else v for k, v in search.items()}
        table = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}
        check_table(SearchSettings, search, where + "search.")
        check_table(cls, table, where)
        return cls(**table, search=SearchSettings(**search))  # type: ignore[arg-type]
