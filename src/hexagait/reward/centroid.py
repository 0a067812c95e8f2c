"""The centroid of a Mamdani output exactly as scikit-fuzzy computes it, for whole batches.

skfuzzy's ``CrispValueCalculator`` upsamples the output universe with the
points where each used output term crosses its activation, then takes the
centroid of the aggregated (max of clipped terms) polyline. Here the base
universe's area and moment are a dot product with trapezoid weights, corrected
only in the segments that hold crossing points: a handful of numpy operations
for a batch, where skfuzzy takes about a millisecond a sample.
"""

from __future__ import annotations

import numpy as np

from hexagait.reward.rulefile import FuzzyVariable, RuleBaseError

_CHUNK = 2048  # samples a chunk: the (chunk x universe) work arrays stay in cache


def segment_index(universe: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Index i of the segment [u_i, u_i+1) holding each x of a uniform universe (clipped).

    Arithmetic, then one step of correction where rounding put x across a
    knot, so that the segment is the one ``np.interp``'s search finds.
    """
    last = len(universe) - 2
    step = (universe[-1] - universe[0]) / (len(universe) - 1)
    index = np.clip(np.floor((x - universe[0]) / step).astype(np.intp), 0, last)
    index -= (x < universe[index]) & (index > 0)
    index += (x >= universe[np.minimum(index + 1, last + 1)]) & (index < last)
    return index


class UnimodalTerm:
    """Where an output term's sampled membership crosses a level: at most twice (unimodal)."""

    def __init__(self, universe: np.ndarray, mf: np.ndarray, where: str) -> None:
        peak_first, peak_last = int(np.argmax(mf)), len(mf) - 1 - int(np.argmax(mf[::-1]))
        rising, falling = mf[: peak_first + 1], mf[peak_last:]
        if np.any(np.diff(rising) < 0) or np.any(np.diff(falling) > 0):
            raise RuleBaseError(f"{where}: membership function is not unimodal")
        self.universe, self.mf = universe, mf
        self.rising, self.falling_reversed = rising, falling[::-1]
        self.peak_last, self.peak = peak_last, float(mf.max())
        # At level 0 skfuzzy looks for mf > 0: fixed indices, found once.
        self._first_positive = int(np.searchsorted(rising, 0.0, side="right"))
        self._falling_zeros = int(np.searchsorted(self.falling_reversed, 0.0, side="right"))

    def crossings(self, level: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Left and right crossing points (N,) of ``level`` and whether each exists.

        Follows skfuzzy's ``_interp_universe_fast``: the points where ``mf >= level``
        (``mf > level`` at level 0) switches, interpolated linearly.
        """
        zero = level == 0.0
        first = np.where(
            zero, self._first_positive, np.searchsorted(self.rising, level, side="left")
        )
        count = len(self.falling_reversed) - np.where(
            zero,
            self._falling_zeros,
            np.searchsorted(self.falling_reversed, level, side="left"),
        )
        last = self.peak_last + count - 1
        nonempty = np.where(zero, self.peak > 0.0, level <= self.peak)
        has_left = nonempty & (first > 0)
        has_right = nonempty & (last < len(self.mf) - 1)
        left = self._point(np.clip(first - 1, 0, len(self.mf) - 2), level)
        right = self._point(np.clip(last, 0, len(self.mf) - 2), level)
        return left, has_left, right, has_right

    def _point(self, idx: np.ndarray, level: np.ndarray) -> np.ndarray:
        u, mf = self.universe, self.mf
        rise = mf[idx + 1] - mf[idx]
        flat = rise == 0.0  # only where no crossing exists; avoids a division by zero
        return u[idx] + (level - mf[idx]) * (u[idx + 1] - u[idx]) / np.where(flat, 1.0, rise)


def _trapezoid_weights(universe: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights w, v with area = y @ w and first moment = y @ v for the polyline through y."""
    x1, dx = universe[:-1], np.diff(universe)
    area = np.zeros_like(universe)
    moment = np.zeros_like(universe)
    area[:-1] += 0.5 * dx
    area[1:] += 0.5 * dx
    moment[:-1] += dx * x1 / 2 + dx**2 / 6
    moment[1:] += dx * x1 / 2 + dx**2 / 3
    return area, moment


def segment_area_moment(
    x1: np.ndarray, y1: np.ndarray, x2: np.ndarray, y2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Area and first moment under straight segments from (x1, y1) to (x2, y2)."""
    dx = x2 - x1
    return 0.5 * dx * (y1 + y2), dx * (x1 * (y1 + y2) / 2 + dx * (y1 + 2 * y2) / 6)


class SkfuzzyCentroid:
    """The centroid of the aggregated output for activations of the used output terms.

    Parameters
    ----------
    output:
        The output variable.
    used:
        The output terms the rules use, in the order of the activation rows.
    source:
        The rule file, for errors.
    """

    def __init__(self, output: FuzzyVariable, used: list[int], source: str = "<rules>") -> None:
        self.output = output
        self._used = used
        self._shapes = [
            UnimodalTerm(output.universe, output.membership[t], f"{source}: output term {t}")
            for t in used
        ]
        self._area_w, self._moment_w = _trapezoid_weights(output.universe)
        self._slopes = np.diff(output.membership, axis=1) / np.diff(output.universe)
        self._support = [
            (
                int(np.flatnonzero(output.membership[t])[0]),
                int(np.flatnonzero(output.membership[t])[-1]) + 1,
            )
            if np.any(output.membership[t])
            else (0, 0)
            for t in used
        ]

    def __call__(self, cuts: np.ndarray) -> np.ndarray:
        """Centroid (N,) of activations ``cuts`` (used terms x N), chunk by chunk.

        Where nothing fired (every cut 0) the value is meaningless: the caller decides.
        """
        n = cuts.shape[1]
        value = np.empty(n)
        for start in range(0, n, _CHUNK):
            part = slice(start, start + _CHUNK)
            value[part] = self._centroid_chunk(cuts[:, part])
        return value

    def _centroid_chunk(self, cuts: np.ndarray) -> np.ndarray:
        """The polyline's area and moment: the base universe's (a dot product with
        trapezoid weights), corrected in each base segment that holds crossing
        points, where skfuzzy's upsampled universe inserts them.
        """
        u, mf = self.output.universe, self.output.membership
        # Crossings: two candidates per used term. A zero activation's crossings
        # fall on universe points (where mf leaves 0) and change nothing: skipped.
        points, valid = [], []
        for k, shape in enumerate(self._shapes):
            left, has_left, right, has_right = shape.crossings(cuts[k])
            firing = cuts[k] > 0.0
            points += [left, right]
            valid += [has_left & firing, has_right & firing]
        crossing = np.where(np.stack(valid, axis=1), np.stack(points, axis=1), np.inf)
        crossing.sort(axis=1)
        real = np.isfinite(crossing)
        safe = np.where(real, crossing, u[-1])
        seg = segment_index(u, safe)
        offset = safe - u[seg]
        crossing_value = np.zeros_like(safe)
        for k, term in enumerate(self._used):
            slope = self._slopes[term][seg]
            np.maximum(
                crossing_value,
                np.minimum(cuts[k][:, None], slope * offset + mf[term][seg]),
                out=crossing_value,
            )
        aggregate = self._aggregate(cuts)
        # Row by row, not BLAS: a sample's value must not depend on its batch.
        area = np.einsum("nm,m->n", aggregate, self._area_w, optimize=False)
        moment = np.einsum("nm,m->n", aggregate, self._moment_w, optimize=False)
        rows = np.arange(aggregate.shape[0])[:, None]
        base_y_left, base_y_right = aggregate[rows, seg], aggregate[rows, seg + 1]

        # Within a base segment, the polyline runs u[seg] -> crossings in order -> u[seg + 1].
        same_as_previous = np.zeros_like(real)
        same_as_previous[:, 1:] = real[:, :-1] & real[:, 1:] & (seg[:, 1:] == seg[:, :-1])
        same_as_next = np.zeros_like(real)
        same_as_next[:, :-1] = same_as_previous[:, 1:]
        prev_x = np.where(same_as_previous, np.roll(safe, 1, axis=1), u[seg])
        prev_y = np.where(same_as_previous, np.roll(crossing_value, 1, axis=1), base_y_left)
        a_in, m_in = segment_area_moment(prev_x, prev_y, safe, crossing_value)
        closes = real & ~same_as_next
        a_out, m_out = segment_area_moment(safe, crossing_value, u[seg + 1], base_y_right)
        a_base, m_base = segment_area_moment(u[seg], base_y_left, u[seg + 1], base_y_right)
        area += np.sum(np.where(real, a_in, 0.0) + np.where(closes, a_out - a_base, 0.0), axis=1)
        moment += np.sum(np.where(real, m_in, 0.0) + np.where(closes, m_out - m_base, 0.0), axis=1)
        return moment / np.fmax(area, np.finfo(float).eps)

    def _aggregate(self, cuts: np.ndarray) -> np.ndarray:
        """Max over used terms of min(cut, membership) on the base universe, (n, M)."""
        aggregate = np.zeros((cuts.shape[1], len(self.output.universe)))
        for k, term in enumerate(self._used):
            lo, hi = self._support[k]  # outside its support a term adds nothing to the max
            clipped = np.minimum(cuts[k][:, None], self.output.membership[term][None, lo:hi])
            np.maximum(aggregate[:, lo:hi], clipped, out=aggregate[:, lo:hi])
        return aggregate
