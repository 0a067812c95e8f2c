"""State-action spaces: which target states the learner may command from each state.

``full`` is the paper's literal 729 x 729. The reduced spaces omit pairs that
cannot help, each by a rule with a physical reason (Bunting and Rogers' 2009
Q-learning hexapod removed 96.11% by excluding opposing leg motions). A mask
acts in action selection and in the max of the update alike. Every state keeps
at least one allowed action (no dead ends), wherever a fall may leave it.

The rules that judge statics take the stability margins of the robot's
footholds (its geometry and walking command); the others need nothing. A
command's trim (``WalkCommand.trim``, a correction of a broken robot's drag)
leaves the space as its untrimmed command's, so that a table learned without
a trim stays one of the same space with it.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hexagait.robot.command import FORWARD, WalkCommand
from hexagait.robot.geometry import DEFAULT_GEOMETRY, HexapodGeometry
from hexagait.robot.legs import LegState
from hexagait.states import DIGIT_WEIGHTS, N_STATES, stability_margins, state_legs_table


def _legs() -> tuple[np.ndarray, np.ndarray]:
    legs = state_legs_table().astype(np.int64)
    return legs[:, None, :], legs[None, :, :]  # (729, 1, 6) from, (1, 729, 6) to


def stable_target(margins: np.ndarray) -> np.ndarray:
    """Target states whose feet carry the body: centre of mass inside the support polygon."""
    return np.broadcast_to(margins > 0.0, (N_STATES, N_STATES))


def no_drag(margins: np.ndarray | None = None) -> np.ndarray:
    """No stance foot is dragged forward (BACK -> FRONT on the ground): it pushes the body back."""
    src, dst = _legs()
    return ~np.any((src == LegState.BACK) & (dst == LegState.FRONT), axis=-1)


def no_opposing_stance(margins: np.ndarray | None = None) -> np.ndarray:
    """Stance feet move together: no foot holds still while another strokes FRONT -> BACK.

    Feet that stay on the ground through a transition are rigidly linked by the
    floor; one that strokes while another holds makes one of them slip.
    """
    src, dst = _legs()
    on_ground = (src != LegState.LIFTED) & (dst != LegState.LIFTED)
    strokes = np.any((src == LegState.FRONT) & (dst == LegState.BACK), axis=-1)
    holds = np.any(on_ground & (src == dst), axis=-1)
    return ~(strokes & holds)


def supported_transition(margins: np.ndarray) -> np.ndarray:
    """The feet on the ground through the transition carry the body at its start and at its end.

    Those feet (stance in both states) are the only support while the others
    lift or land; their support polygon, at their start and at their end
    positions, must hold the centre of mass (McGhee and Frank, applied to the move).
    """
    src, dst = _legs()
    through = (src != LegState.LIFTED) & (dst != LegState.LIFTED)
    at_start = np.where(through, src, LegState.LIFTED) @ DIGIT_WEIGHTS
    at_end = np.where(through, dst, LegState.LIFTED) @ DIGIT_WEIGHTS
    return (margins[at_start] > 0.0) & (margins[at_end] > 0.0)


def stand_up() -> np.ndarray:
    """Targets with all six feet on the ground: how a robot lying on its belly gets up."""
    all_down = np.all(state_legs_table() != LegState.LIFTED, axis=1)
    return np.broadcast_to(all_down, (N_STATES, N_STATES))


@dataclass(frozen=True)
class Rule:
    """One reduction rule: its name, the pairs it keeps (given the states' stability
    margins), and why."""

    name: str
    keeps: Callable[[np.ndarray], np.ndarray]

    @property
    def why(self) -> str:
        """The rule's reason, from its docstring."""
        return (self.keeps.__doc__ or "").strip().splitlines()[0]


RULES: dict[str, Rule] = {
    rule.name: rule
    for rule in (
        Rule("stable_target", stable_target),
        Rule("no_drag", no_drag),
        Rule("no_opposing_stance", no_opposing_stance),
        Rule("supported_transition", supported_transition),
    )
}

SPACES: dict[str, tuple[str, ...]] = {
    "full": (),
    "stable": ("stable_target",),
    "reduced": ("stable_target", "no_drag", "no_opposing_stance", "supported_transition"),
}
"""Each space and the rules it applies."""


@functools.lru_cache(maxsize=64)
def action_mask(
    space: str, geometry: HexapodGeometry = DEFAULT_GEOMETRY, command: WalkCommand = FORWARD
) -> np.ndarray:
    """Allowed (state, action) pairs of a space for a robot's footholds, shape (729, 729),
    read-only.

    Where the rules leave a state without any action (the body on the floor:
    s0, or what a fall leaves, such as one foot down), the robot stands up on
    all six feet, without dragging one: those targets are allowed, so that
    the learner can always get up (64 targets from s0). A trim is left out.
    """
    if space not in SPACES:
        raise ValueError(f"unknown space {space!r}; one of {', '.join(SPACES)}")
    if command.trim:
        return action_mask(space, geometry, command.trimmed(0.0))
    margins = stability_margins(geometry, command)
    mask = np.ones((N_STATES, N_STATES), dtype=bool)
    for name in SPACES[space]:
        mask &= RULES[name].keeps(margins)
    dead = ~mask.any(axis=1)
    if dead.any():
        mask[dead] = (stand_up() & no_drag())[dead]
    mask.setflags(write=False)
    return mask


def removal_report(space: str) -> list[tuple[str, float]]:
    """Share of the 531,441 pairs each rule of a space removes, alone, and the space's total."""
    margins = stability_margins()
    rows = [(name, 1.0 - float(RULES[name].keeps(margins).mean())) for name in SPACES[space]]
    rows.append((f"{space} (all together)", 1.0 - float(action_mask(space).mean())))
    return rows
