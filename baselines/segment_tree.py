"""Sum and min segment trees over a fixed number of leaves, updated and queried a batch at a time.

The data structure behind proportional prioritized replay (Schaul et al. 2016, SPEC §8): the sum tree
samples index i with probability p_i / Σ p in O(log N), the min tree gives min p for the weight
normalisation. Every operation takes a whole batch and walks the tree level by level in numpy, so the
cost per batch is O(log N) numpy calls rather than O(batch · log N) Python steps.
"""

from __future__ import annotations

import operator
from collections.abc import Callable

import numpy as np


class SegmentTree:
    """A complete binary tree stored in an array: node 1 is the root, node n has children 2n and 2n + 1.

    ``capacity`` leaves (rounded up to a power of two) hold the values; every inner node holds
    ``op`` of its two children. Leaves that were never set hold ``neutral``.
    """

    _scalar_op: Callable[[float, float], float]
    """The Python-scalar twin of ``op``, a class attribute so that pickled trees (checkpoints) hold only data."""

    def __init__(self, capacity: int, op: np.ufunc, neutral: float) -> None:
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        self.capacity = capacity
        self._n_leaves = 1 << (capacity - 1).bit_length()
        self._depth = self._n_leaves.bit_length() - 1
        self._op = op
        self._tree = np.full(2 * self._n_leaves, neutral, dtype=np.float64)

    @property
    def root(self) -> float:
        """``op`` over every leaf."""
        return float(self._tree[1])

    def leaves(self, indices: np.ndarray) -> np.ndarray:
        """The values stored at leaf ``indices``."""
        return self._tree[self._n_leaves + np.asarray(indices, dtype=np.int64)]

    def ancestor_levels(self, indices: np.ndarray) -> list[np.ndarray]:
        """The distinct ancestors of leaf ``indices``, level by level from the leaves' parents to the root.

        Trees of the same capacity share them, so a caller updating several trees computes them once.
        """
        nodes = np.sort(self._n_leaves + np.asarray(indices, dtype=np.int64))
        levels = []
        for _ in range(self._depth):
            nodes = nodes // 2
            # nodes stay sorted, so dropping repeats is a comparison with the neighbour (no np.unique)
            nodes = nodes[np.concatenate(([True], nodes[1:] != nodes[:-1]))]
            levels.append(nodes)
        return levels

    def update(self, indices: np.ndarray, values: np.ndarray, levels: list[np.ndarray] | None = None) -> None:
        """Set leaf ``indices`` to ``values`` and recompute their ancestors (``levels``, if already known).

        A duplicated index gets one of its values, unspecified which: pass unique indices.
        """
        indices = np.asarray(indices, dtype=np.int64)
        if indices.size and (indices.min() < 0 or indices.max() >= self.capacity):
            raise IndexError(f"leaf indices must be in [0, {self.capacity}), got {indices.min()}…{indices.max()}")
        if indices.size == 1 and levels is None:
            self._update_one(int(indices[0]), float(np.asarray(values).reshape(-1)[0]))
            return
        self._tree[self._n_leaves + indices] = values
        for nodes in self.ancestor_levels(indices) if levels is None else levels:
            self._tree[nodes] = self._op(self._tree[2 * nodes], self._tree[2 * nodes + 1])

    def _update_one(self, index: int, value: float) -> None:
        """The one-leaf update (every new transition) in plain Python: faster than numpy on scalars."""
        tree, op = self._tree, self._scalar_op
        node = self._n_leaves + index
        tree[node] = value
        for _ in range(self._depth):
            node //= 2
            tree[node] = op(tree[2 * node], tree[2 * node + 1])


class SumTree(SegmentTree):
    """Sum segment tree with a batched prefix-sum search."""

    _scalar_op = staticmethod(operator.add)

    def __init__(self, capacity: int) -> None:
        super().__init__(capacity, np.add, 0.0)

    def find_prefixsum(self, prefix: np.ndarray) -> np.ndarray:
        """For each value u in ``prefix`` (0 <= u < root), the leaf i with Σ_{j<i} p_j <= u < Σ_{j<=i} p_j.

        Ties go right, so leaves of value zero are never returned while u < root.
        """
        values = np.array(prefix, dtype=np.float64)
        nodes = np.ones(values.shape, dtype=np.int64)
        for _ in range(self._depth):
            left = 2 * nodes
            left_sum = self._tree[left]
            go_right = values >= left_sum
            values = np.where(go_right, values - left_sum, values)
            nodes = left + go_right
        # Floating-point round-off near the root total can step one leaf past the last non-empty one.
        return np.minimum(nodes - self._n_leaves, self.capacity - 1)


class MinTree(SegmentTree):
    """Min segment tree; unset leaves hold +inf."""

    _scalar_op = staticmethod(min)

    def __init__(self, capacity: int) -> None:
        super().__init__(capacity, np.minimum, np.inf)
