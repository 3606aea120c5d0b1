"""The batched sum and min trees behind PER (baselines/segment_tree.py)."""

import numpy as np
import pytest

from baselines.segment_tree import MinTree, SumTree


def test_sums_after_updates_match_hand_computed_totals():
    tree = SumTree(5)
    tree.update(np.arange(5), np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    assert tree.root == 15.0
    tree.update(np.array([1, 3]), np.array([10.0, 0.0]))
    assert tree.root == 1.0 + 10.0 + 3.0 + 0.0 + 5.0
    np.testing.assert_array_equal(tree.leaves(np.arange(5)), [1.0, 10.0, 3.0, 0.0, 5.0])


def test_repeated_updates_do_not_accumulate_round_off():
    tree = SumTree(1000)
    rng = np.random.default_rng(0)
    values = rng.uniform(size=1000)
    tree.update(np.arange(1000), values)
    for _ in range(50):
        idx = rng.integers(0, 1000, size=64)
        values[idx] = rng.uniform(size=64)
        tree.update(idx, values[idx])
    assert tree.root == pytest.approx(values.sum(), rel=1e-12)


def test_prefix_search_returns_the_leaf_whose_interval_holds_the_value():
    tree = SumTree(5)
    tree.update(np.arange(5), np.array([1.0, 10.0, 3.0, 0.0, 5.0]))
    # cumulative sums: [0,1) -> 0, [1,11) -> 1, [11,14) -> 2, leaf 3 is empty, [14,19) -> 4
    found = tree.find_prefixsum(np.array([0.0, 0.99, 1.0, 10.99, 11.0, 13.99, 14.0, 18.99]))
    np.testing.assert_array_equal(found, [0, 0, 1, 1, 2, 2, 4, 4])


def test_min_tree_tracks_the_smallest_set_leaf():
    tree = MinTree(6)
    assert tree.root == np.inf
    tree.update(np.array([0, 4]), np.array([3.0, 2.0]))
    assert tree.root == 2.0
    tree.update(np.array([4]), np.array([7.0]))
    assert tree.root == 3.0


def test_update_rejects_indices_outside_the_capacity():
    with pytest.raises(IndexError, match="leaf indices"):
        SumTree(4).update(np.array([4]), np.array([1.0]))


def test_one_leaf_updates_and_batch_updates_build_the_same_tree():
    values = np.random.default_rng(3).uniform(size=37)
    one_by_one, batched = SumTree(37), SumTree(37)
    for i, value in enumerate(values):
        one_by_one.update(np.array([i]), np.array([value]))
    batched.update(np.arange(37), values)
    np.testing.assert_allclose(one_by_one._tree, batched._tree, rtol=1e-12)
