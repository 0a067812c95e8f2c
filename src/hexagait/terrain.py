"""The ground the robot walks on: flat, or a heightfield drawn from a seed at a difficulty.

A :class:`Terrain` is a slot of the scenario. Flat is today's plane, bit for
bit. Every other kind is a heightfield of ``CELL_M`` cells over a strip
ahead of the robot, drawn from the terrain's own seed, with a flat start
platform around the origin (as legged_gym's tiles have one in their centre).

Difficulty runs from 0 to 1. Its scale is legged_gym's terrain curriculum
(Rudin et al., 2021, ``legged_gym/utils/terrain.py``), built for ANYmal C,
whose base stands ``LEGGED_GYM_BASE_HEIGHT_M`` high, scaled to this robot by
the ratio of standing body heights: every length of a legged_gym level
times ``scale = body_height_m / 0.5`` (0.16 for the PhantomX); angles are
kept. :func:`level_figures` states each kind's figures at a difficulty.
The module knows nothing of the robot but its standing height, so that the
robot's model (``robot.mjcf``) can build the ground from it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from hexagait.facts import (
    CELL_M,
    HALF_WIDTH_M,
    LEGGED_GYM_BASE_HEIGHT_M,
    LEVELS,
    PIT_DEPTH_M,
    PLATFORM_HALF_M,
    SUCCESS_DISTANCE_M,
    SUCCESS_TRANSITIONS,
    X_RANGE_M,
)

TERRAIN_KINDS = ("flat", "rough", "steps", "slope", "obstacles", "gaps", "stones")
"""Kinds of ground, in order of the tables."""
DRAWN_KINDS = TERRAIN_KINDS[1:]
"""The kinds drawn as heightfields at a difficulty: every kind but flat."""


@dataclass(frozen=True)
class Terrain:
    """A kind of ground, its difficulty in [0, 1], and the seed its heights are drawn from."""

    kind: str = "flat"
    difficulty: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in TERRAIN_KINDS:
            raise ValueError(f"unknown terrain {self.kind!r}; one of {', '.join(TERRAIN_KINDS)}")
        if not 0.0 <= self.difficulty <= 1.0:
            raise ValueError(f"terrain difficulty must be in [0, 1], got {self.difficulty}")
        if self.seed < 0:
            raise ValueError(f"terrain seed must be non-negative, got {self.seed}")

    @classmethod
    def parse(cls, text: str) -> Terrain:
        """``KIND[:DIFFICULTY[:SEED]]``, as ``rough:0.4`` or ``gaps:1:7``."""
        parts = text.strip().split(":")
        if len(parts) > 3 or not parts[0]:
            raise ValueError(f"terrain {text!r}: give KIND[:DIFFICULTY[:SEED]], as rough:0.4")
        try:
            difficulty = float(parts[1]) if len(parts) > 1 else 0.0
            seed = int(parts[2]) if len(parts) > 2 else 0
        except ValueError:
            raise ValueError(
                f"terrain {text!r}: the difficulty is a number in [0, 1], the seed an integer"
            ) from None
        return cls(parts[0].lower(), difficulty, seed)

    def __str__(self) -> str:
        return self.kind if self.flat else f"{self.kind}:{self.difficulty:g}:{self.seed}"

    @property
    def flat(self) -> bool:
        """Today's plane: no heightfield at all."""
        return self.kind == "flat"

    def heights_m(self, body_height_m: float) -> np.ndarray:
        """Ground height of every cell for a robot standing ``body_height_m`` high, shape
        (rows along y, columns along x), read-only; cell ``[r, c]`` is at
        :func:`cell_centres_m`."""
        return _heights(self, body_height_m)


def scale(body_height_m: float) -> float:
    """Lengths of a legged_gym level times this are those of a robot standing this high."""
    return body_height_m / LEGGED_GYM_BASE_HEIGHT_M


def level_figures(kind: str, difficulty: float, body_height_m: float) -> dict[str, Any]:
    """What a difficulty means for a kind of ground: legged_gym's figures, scaled.

    rough: bumps of ``amplitude_m`` either way (legged_gym's rough slopes hold
    +-5 cm at every level; here it grows to +-10 cm, scaled) every
    ``length_m`` (its 0.2 m). steps: pyramid stairs, ``0.05 + 0.18 d`` m high,
    0.31 m deep. slope: ``0.4 d`` rad up, then down. obstacles: 20 blocks an
    8 m tile, 1 to 2 m a side, ``0.05 + 0.2 d`` m up or down. gaps: ``1.0 d``
    m wide across the way. stones: ``1.5 (1.05 - d)`` m stones, 0.05 m apart
    at level 0 and 0.1 m above, over a pit.
    """
    s = scale(body_height_m)
    d = difficulty
    figures = {
        "flat": {},
        "rough": {"amplitude_m": 0.1 * d * s, "length_m": 0.2 * s},
        "steps": {"height_m": (0.05 + 0.18 * d) * s, "depth_m": 0.31 * s},
        "slope": {"angle_deg": float(np.degrees(0.4 * d)), "run_m": 1.0},
        "obstacles": {
            "height_m": (0.05 + 0.2 * d) * s,
            "size_m": (1.0 * s, 2.0 * s),
            "per_m2": 20 / (8.0 * s) ** 2,
        },
        "gaps": {"width_m": 1.0 * d * s, "spacing_m": 0.4},
        "stones": {"size_m": 1.5 * (1.05 - d) * s, "distance_m": (0.05 if d == 0 else 0.1) * s},
    }
    return figures[kind]


def cell_centres_m() -> tuple[np.ndarray, np.ndarray]:
    """The heightfield's cell centres along x (columns) and y (rows)."""
    x = np.arange(X_RANGE_M[0], X_RANGE_M[1] + CELL_M / 2, CELL_M)
    y = np.arange(-HALF_WIDTH_M, HALF_WIDTH_M + CELL_M / 2, CELL_M)
    return x, y


@functools.lru_cache(maxsize=64)  # 64 heightfields: about 40 MB
def _heights(terrain: Terrain, body_height_m: float) -> np.ndarray:
    x, y = cell_centres_m()
    xx, yy = np.meshgrid(x, y)
    rng = np.random.default_rng([terrain.seed, TERRAIN_KINDS.index(terrain.kind)])
    f = level_figures(terrain.kind, terrain.difficulty, body_height_m)
    ahead = xx - PLATFORM_HALF_M  # distance past the platform's front edge
    if terrain.kind == "flat":
        z = np.zeros_like(xx)
    elif terrain.kind == "rough":
        z = _bumps(xx, yy, f["amplitude_m"], f["length_m"], rng)
    elif terrain.kind == "steps":
        climb = np.floor(np.maximum(ahead, 0.0) / f["depth_m"])
        top = np.floor(1.0 / f["depth_m"])  # stairs up for a metre, then down
        z = f["height_m"] * np.maximum(np.minimum(climb, 2 * top - climb), 0.0)
        z = _shift_x(z, rng.uniform(0.0, f["depth_m"]))  # the seed moves the stairs
    elif terrain.kind == "slope":
        run = f["run_m"]
        rise = np.tan(np.radians(f["angle_deg"]))
        along = np.clip(ahead - rng.uniform(0.0, 0.1), 0.0, None)
        z = rise * np.maximum(np.minimum(along, 2 * run + 0.3 - along), 0.0)
        z = np.minimum(z, rise * run)
    elif terrain.kind == "obstacles":
        z = _blocks(xx, yy, f, rng)
    elif terrain.kind == "gaps":
        z = np.zeros_like(xx)
        if f["width_m"] > 0:
            first = PLATFORM_HALF_M + rng.uniform(0.05, 0.15)
            for start in np.arange(first, X_RANGE_M[1], f["spacing_m"] + f["width_m"]):
                z[(xx >= start) & (xx < start + f["width_m"])] = -PIT_DEPTH_M
    else:  # stones
        z = _stones(xx, yy, f, rng)
    z = np.where((np.abs(xx) <= PLATFORM_HALF_M) & (np.abs(yy) <= PLATFORM_HALF_M), 0.0, z)
    z.setflags(write=False)
    return z


def _shift_x(z: np.ndarray, shift_m: float) -> np.ndarray:
    """The field moved ``shift_m`` along +x (the columns), the edge held."""
    cells = round(shift_m / CELL_M)
    if cells == 0:
        return z
    return np.concatenate([np.repeat(z[:, :1], cells, axis=1), z[:, :-cells]], axis=1)


def _bumps(xx: np.ndarray, yy: np.ndarray, amplitude_m: float, length_m: float, rng) -> np.ndarray:
    """Heights uniform in +-amplitude on a grid ``length_m`` apart, bilinear between."""
    from scipy.interpolate import RegularGridInterpolator

    gx = np.arange(X_RANGE_M[0], X_RANGE_M[1] + length_m, length_m)
    gy = np.arange(-HALF_WIDTH_M, HALF_WIDTH_M + length_m, length_m)
    knots = rng.uniform(-amplitude_m, amplitude_m, (len(gx), len(gy)))
    field = RegularGridInterpolator((gx, gy), knots)
    return field(np.stack([xx.ravel(), yy.ravel()], axis=1)).reshape(xx.shape)


def _blocks(xx: np.ndarray, yy: np.ndarray, f: dict, rng) -> np.ndarray:
    """legged_gym's discrete obstacles: blocks up or down by the height or half of it."""
    z = np.zeros_like(xx)
    area = (X_RANGE_M[1] - X_RANGE_M[0]) * 2 * HALF_WIDTH_M
    h = f["height_m"]
    for _ in range(round(f["per_m2"] * area)):
        w, d = rng.uniform(*f["size_m"], size=2)
        cx = rng.uniform(X_RANGE_M[0], X_RANGE_M[1])
        cy = rng.uniform(-HALF_WIDTH_M, HALF_WIDTH_M)
        inside = (np.abs(xx - cx) <= w / 2) & (np.abs(yy - cy) <= d / 2)
        z[inside] = rng.choice([-h, -h / 2, h / 2, h])
    return z


def _stones(xx: np.ndarray, yy: np.ndarray, f: dict, rng) -> np.ndarray:
    """legged_gym's stepping stones: square stones at height 0 in rows, each row shifted
    at random, over a pit."""
    z = np.full_like(xx, -PIT_DEPTH_M)
    pitch = f["size_m"] + f["distance_m"]
    offsets = rng.uniform(0.0, pitch, size=int(np.ceil(2 * HALF_WIDTH_M / pitch)) + 1)
    row = np.floor((yy + HALF_WIDTH_M) / pitch).astype(int)
    in_row = (yy + HALF_WIDTH_M) - row * pitch < f["size_m"]
    along = (xx - X_RANGE_M[0] + offsets[row]) % pitch < f["size_m"]
    z[in_row & along] = 0.0
    return z


@dataclass(frozen=True)
class TerrainCurriculum:
    """Training ground drawn robot by robot: legged_gym's terrain curriculum, scaled.

    Robot ``r`` walks kind ``kinds[r % len(kinds)]`` (legged_gym's columns) at
    its own level (its rows: difficulty 0 and :data:`LEVELS`), on one of
    ``draws`` tiles of that kind and level, drawn anew every episode. It
    starts at level 0. After each episode it moves up a level when it walked
    at the pace a terrain success needs (:data:`SUCCESS_DISTANCE_M` in
    :data:`SUCCESS_TRANSITIONS`), down when under half of that; one that
    passes the top level goes to a level drawn at random, as in legged_gym,
    so that the easy levels are not forgotten. Tile seeds start at
    ``TILE_SEED`` (above the terrain table's draws, 0 to 19) and depend on the
    run's seed, so a training tile is never an evaluation draw.

    With ``held_difficulty`` every robot trains at that one difficulty and
    never moves (an expert for the hardest ground, without the climb).
    """

    kinds: tuple[str, ...]
    draws: int = 10
    held_difficulty: float | None = None

    TILE_SEED = 1000

    def __post_init__(self) -> None:
        if not self.kinds:
            raise ValueError("a terrain curriculum needs at least one kind of ground")
        for kind in self.kinds:
            if kind not in DRAWN_KINDS:
                others = ", ".join(DRAWN_KINDS)
                raise ValueError(f"curriculum terrain {kind!r} is not one of {others}")
        if self.draws < 1:
            raise ValueError(f"a curriculum needs at least 1 tile a level, got {self.draws}")
        if self.held_difficulty is not None and not 0.0 <= self.held_difficulty <= 1.0:
            raise ValueError(f"a held difficulty is in [0, 1], got {self.held_difficulty}")

    @classmethod
    def parse(cls, text: str) -> TerrainCurriculum:
        """``KIND[,KIND...]`` or ``all``, as ``rough,gaps``; ``@D`` holds every robot at
        difficulty ``D``, as ``steps@1.0``."""
        kinds, held, difficulty = text.partition("@")
        words = [w.strip().lower() for w in kinds.split(",") if w.strip()]
        if words == ["all"]:
            words = list(DRAWN_KINDS)
        if not held:
            return cls(tuple(words))
        try:
            value = float(difficulty)
        except ValueError:
            raise ValueError(
                f"a held difficulty is a number in [0, 1], got {difficulty!r}"
            ) from None
        return cls(tuple(words), held_difficulty=value)

    def __str__(self) -> str:
        held = "" if self.held_difficulty is None else f"@{self.held_difficulty:g}"
        return ",".join(self.kinds) + held

    @property
    def levels(self) -> tuple[float, ...]:
        """The difficulties, from the bottom level up (one, where it is held)."""
        if self.held_difficulty is not None:
            return (self.held_difficulty,)
        return (0.0, *LEVELS)

    def kind_of(self, robot: int) -> str:
        """The kind of ground robot ``robot`` trains on."""
        return self.kinds[robot % len(self.kinds)]

    def tile(self, robot: int, level: int, draw: int, run_seed: int) -> Terrain:
        """Robot ``robot``'s ground at ``level`` on tile ``draw`` of a run seeded ``run_seed``."""
        seed = self.TILE_SEED + self.draws * run_seed + draw
        return Terrain(self.kind_of(robot), self.levels[level], seed)

    def next_level(self, level: int, walked_m: float, transitions: int, rng) -> int:
        """The level after an episode of ``transitions`` that got ``walked_m`` along +x
        (held: the one level, 0, whatever the walk)."""
        pace_m = SUCCESS_DISTANCE_M / SUCCESS_TRANSITIONS * transitions
        if walked_m >= pace_m:
            level += 1
        elif walked_m < pace_m / 2:
            level -= 1
        if level >= len(self.levels):
            return int(rng.integers(len(self.levels)))
        return max(level, 0)
