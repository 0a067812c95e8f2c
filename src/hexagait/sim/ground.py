"""What a robot senses of the ground where its feet may land: support, a hole, or too high.

A real hexapod looks before it steps: legged_gym's policy is given the
terrain's heights at points around its base, measured in the base's frame,
and SafeSteps (arXiv 2307.12664) turns such heights into a feasibility
vector over each foot's candidate footholds. Here every leg's candidate
footholds (``robot.footholds.candidate_footholds_m``) are placed where they
will be after the transition, in the world, from the body's pose; the
heightfield is read under each foot at ``FOOT_SAMPLES`` points (its centre
and four points on its rim, so that a foot over an edge is not taken for
one on support), with the scenario's noise on each height
(``Physics.height_noise_m``); and each foothold gets one of three classes
against the ground the robot stands on (the plane of its supporting feet,
as the reflex's ground plane is; level with the ground under its centre
when it lies on its belly):

- ``HOLE``: some sample lies deeper than the leg reaches below that ground
  (the landing reflex would not find the floor there);
- ``HIGH``: some sample lies higher than a lifted foot clears, with a
  foot's width to spare (it would stop on the edge or drive into it);
- ``SUPPORT`` otherwise.

On flat ground (no heightfield) every foothold is support. The heights are
read from the same heightfield MuJoCo collides with (its vertices, nearest
one), so sensing and physics cannot disagree but for the noise.
"""

from __future__ import annotations

import functools
from enum import IntEnum

import numpy as np

from hexagait.facts import CELL_M, FOOT_SAMPLE_OFFSETS, HALF_WIDTH_M, X_RANGE_M
from hexagait.robot.codec import DIGIT_WEIGHTS, state_legs_table
from hexagait.robot.command import WalkCommand
from hexagait.robot.geometry import HexapodGeometry
from hexagait.robot.legs import LegState
from hexagait.sim.reflex import depth_range_m
from hexagait.sim.sensing import plane_fit, rotate_by_quat
from hexagait.terrain import Terrain


class Ground(IntEnum):
    """The class of ground under a candidate foothold."""

    SUPPORT = 0
    HOLE = 1
    HIGH = 2


N_GROUND_CLASSES = len(Ground)

_RIM = np.array(FOOT_SAMPLE_OFFSETS)
FOOT_SAMPLES = len(_RIM)
"""Heights read under each foot: its centre and four points on its rim."""


@functools.lru_cache(maxsize=64)
def reach_m(geometry: HexapodGeometry, command: WalkCommand) -> tuple[float, float]:
    """How far below the nominal ground a foot still finds the floor, and how far above
    it a lifted foot clears with a foot's width to spare: (deepest, highest), metres."""
    deepest = depth_range_m(geometry, command)[1]
    highest = geometry.lift_height_m - 2.0 * geometry.foot_radius_m
    return float(deepest), float(highest)


def ground_heights_m(terrain: Terrain, body_height_m: float, xy_m: np.ndarray) -> np.ndarray:
    """The ground's height at world points ``xy_m`` (..., 2): the heightfield's nearest
    vertex (its edge beyond the field), 0 on flat ground."""
    if terrain.flat:
        return np.zeros(xy_m.shape[:-1])
    heights = terrain.heights_m(body_height_m)
    rows, cols = heights.shape
    col = np.clip(np.rint((xy_m[..., 0] - X_RANGE_M[0]) / CELL_M).astype(np.int64), 0, cols - 1)
    row = np.clip(np.rint((xy_m[..., 1] + HALF_WIDTH_M) / CELL_M).astype(np.int64), 0, rows - 1)
    return heights[row, col]


def stance_plane(
    terrains: list[Terrain],
    body_qpos: np.ndarray,
    feet_m: np.ndarray,
    support: np.ndarray,
    geometry: HexapodGeometry,
) -> np.ndarray:
    """The ground each robot stands on, as world planes ``z = a + b x + c y`` (N, 3).

    Through the soles of its supporting feet (``feet_m`` (N, 6, 3), foot centres
    in the body's frame; ``support`` (N, 6)), level at their mean height where
    fewer than three support it; with none (on its belly, about to stand up),
    level at the median ground under its feet.
    """
    world = body_qpos[:, None, :3] + rotate_by_quat(body_qpos[:, 3:7], feet_m)
    plane = plane_fit(world[..., :2], world[..., 2] - geometry.foot_radius_m, support)
    for robot in np.flatnonzero(~support.any(axis=1)):
        under = ground_heights_m(terrains[robot], geometry.body_height_m, world[robot, :, :2])
        plane[robot] = [np.median(under), 0.0, 0.0]
    return plane


def sense_ground(
    terrains: list[Terrain],
    body_qpos: np.ndarray,
    footholds_m: np.ndarray,
    plane: np.ndarray,
    geometry: HexapodGeometry,
    commands: list[WalkCommand],
    noise_m: np.ndarray | None = None,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """The class of ground (:class:`Ground`) under every candidate foothold, (N, 6, K) int8.

    ``footholds_m`` (N, 6, K, 3): the candidates' foot centres in each body's
    frame, whose pose in the world is ``body_qpos`` (N, 7: position and
    quaternion w, x, y, z); ``plane`` (N, 3): the ground the robot stands on
    (:func:`stance_plane`), which each height is measured from; ``terrains``:
    each robot's ground; ``commands``: each robot's walking command (its
    legs' reach); ``noise_m`` (N,): the standard deviation of each robot's
    height readings, drawn from ``rng`` where any is above 0.
    """
    n, legs, k, _ = footholds_m.shape
    if all(t.flat for t in terrains) and (noise_m is None or not np.any(noise_m > 0)):
        return np.full((n, legs, k), Ground.SUPPORT, dtype=np.int8)
    under = np.concatenate([geometry.foot_radius_m * _RIM, np.zeros((FOOT_SAMPLES, 1))], axis=1)
    samples = (footholds_m[:, :, :, None, :] + under).reshape(n, -1, 3)
    world = body_qpos[:, None, :3] + rotate_by_quat(body_qpos[:, 3:7], samples)
    xy = world[..., :2].reshape(n, legs, k, FOOT_SAMPLES, 2)
    ground = np.stack(
        [
            ground_heights_m(terrain, geometry.body_height_m, xy[i])
            for i, terrain in enumerate(terrains)
        ]
    )
    if noise_m is not None and np.any(noise_m > 0):
        if rng is None:
            raise ValueError("height noise needs a generator to draw it from")
        ground = ground + noise_m[:, None, None, None] * rng.standard_normal(ground.shape)
    stood_on = (
        plane[:, None, None, None, 0]
        + plane[:, None, None, None, 1] * xy[..., 0]
        + plane[:, None, None, None, 2] * xy[..., 1]
    )
    depth = stood_on - ground  # below the ground stood on: positive
    reach = np.array([reach_m(geometry, c) for c in commands])  # (N, 2)
    deepest, highest = reach[:, 0, None, None, None], reach[:, 1, None, None, None]
    classes = np.full((n, legs, k), Ground.SUPPORT, dtype=np.int8)
    classes[(depth < -highest).any(axis=-1)] = Ground.HIGH
    classes[(depth > deepest).any(axis=-1)] = Ground.HOLE
    return classes


def choose_footholds(classes: np.ndarray) -> np.ndarray:
    """Each leg's foothold (N, 6): the first candidate in order of preference sensed as
    support; where none is, the first that is not a hole (ground too high: the reflex
    stops the foot on it); where every one is a hole, the paper's (0), where a blind
    foot would land."""
    support = classes == Ground.SUPPORT
    not_hole = classes != Ground.HOLE
    return np.where(
        support.any(axis=-1),
        np.argmax(support, axis=-1),
        np.where(not_hole.any(axis=-1), np.argmax(not_hole, axis=-1), 0),
    )


def held_off_holes(commanded: np.ndarray, targets: np.ndarray, classes: np.ndarray) -> np.ndarray:
    """Target states (N,) with every leg that would land where each of its footholds is a
    hole (``classes`` (N, 6, K) for those targets) held lifted instead: the mask of a
    foothold a foot must not be put on, applied to a command. Ground too high is not
    masked: a foot stops on it, and holding the leg up would not bring it nearer."""
    legs = state_legs_table()
    src, dst = legs[commanded], legs[targets].copy()
    landing = (src == LegState.LIFTED) & (dst != LegState.LIFTED)
    dst[landing & (classes == Ground.HOLE).all(axis=-1)] = LegState.LIFTED
    return dst @ DIGIT_WEIGHTS
