"""Sum and min segment trees over a fixed number of leaves, updated and queried a batch at a time.

The data structure behind proportional prioritized replay (Schaul et al. 2016, SPEC §8): the sum tree
samples index i with probability p_i / Σ p in O(log N), the min tree gives min p for the weight
normalisation. Every operation takes a whole batch and walks the tree level by level in numpy, so the
cost per batch is O(log N) numpy calls rather than O(batch · log N) Python steps.
"""

from __future__ import annotations

import numpy as np


class SegmentTree:
    """A complete binary tree stored in an array: node 1 is the root, node n has children 2n and 2n + 1.

    ``capacity`` leaves (rounded up to a power of two) hold the values; every inner node holds
    ``op`` of its two children. Leaves that were never set hold ``neutral``.
    """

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

    def update(self, indices: np.ndarray, values: np.ndarray) -> None:
        """Set leaf ``indices`` to ``values`` and recompute their ancestors.

        A duplicated index gets one of its values, unspecified which: pass unique indices.
        """
        indices = np.asarray(indices, dtype=np.int64)
        if indices.size and (indices.min() < 0 or indices.max() >= self.capacity):
            raise IndexError(f"leaf indices must be in [0, {self.capacity}), got {indices.min()}…{indices.max()}")
        nodes = self._n_leaves + indices
        self._tree[nodes] = values
        for _ in range(self._depth):
            nodes = np.unique(nodes // 2)
            self._tree[nodes] = self._op(self._tree[2 * nodes], self._tree[2 * nodes + 1])


class SumTree(SegmentTree):
    """Sum segment tree with a batched prefix-sum search."""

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

    def __init__(self, capacity: int) -> None:
        super().__init__(capacity, np.minimum, np.inf)
