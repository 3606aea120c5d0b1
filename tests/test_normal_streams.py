"""NormalStreams hands out exactly the normals of scalar draws, and leaves each generator where they would."""

import numpy as np

from auvbench.normal_streams import NormalStreams


def _scalar_reference(seed: int, counts: list[int]) -> list[list[float]]:
    rng = np.random.default_rng(seed)
    return [[float(rng.standard_normal()) for _ in range(count)] for count in counts]


def test_take_equals_scalar_draws_across_refills():
    counts = [[3, 0, 7], [5, 2, 0], [0, 4, 4]] * 9  # three rows, refills at block 8 mid-stream
    generators = [np.random.default_rng(seed) for seed in (1, 2, 3)]
    streams = NormalStreams(generators, block=8)
    expected = [_scalar_reference(seed, [step[row] for step in counts]) for row, seed in enumerate((1, 2, 3))]
    for t, step in enumerate(counts):
        values = streams.take(np.arange(3), np.asarray(step))
        assert values.shape == (3, max(step))
        for row in range(3):
            assert values[row, : step[row]].tolist() == expected[row][t]
            assert (values[row, step[row] :] == 0.0).all()


def test_take_of_a_subset_of_rows_leaves_the_others_untouched():
    streams = NormalStreams([np.random.default_rng(0), np.random.default_rng(1)], block=4)
    streams.take(np.asarray([1]), np.asarray([3]))
    first = streams.take(np.asarray([0]), np.asarray([2]))
    assert first[0].tolist() == _scalar_reference(0, [2])[0]


def test_release_leaves_the_generator_where_scalar_draws_would():
    generator = np.random.default_rng(5)
    streams = NormalStreams([generator], block=16)
    streams.take(np.asarray([0]), np.asarray([3]))
    streams.release(0)
    reference = np.random.default_rng(5)
    reference.standard_normal(3)
    assert generator.integers(0, 10**9) == reference.integers(0, 10**9)
    # after the release the stream goes on from the generator, also past another draw
    values = streams.take(np.asarray([0]), np.asarray([2]))
    assert values[0].tolist() == reference.standard_normal(2).tolist()


def test_forget_drops_values_of_a_replaced_generator():
    generators = [np.random.default_rng(5)]
    streams = NormalStreams(generators, block=16)
    streams.take(np.asarray([0]), np.asarray([3]))
    generators[0] = np.random.default_rng(9)
    streams.forget(0)
    assert streams.take(np.asarray([0]), np.asarray([2]))[0].tolist() == _scalar_reference(9, [2])[0]


def test_a_take_wider_than_the_block_grows_the_blocks_and_keeps_the_stream():
    generators = [np.random.default_rng(0), np.random.default_rng(1)]
    streams = NormalStreams(generators, block=4)
    first = streams.take(np.asarray([0, 1]), np.asarray([3, 1]))
    wide = streams.take(np.asarray([0, 1]), np.asarray([9, 2]))
    assert streams.block >= 9
    expected = [_scalar_reference(seed, [3, 9]) for seed in (0, 1)]
    assert first[0, :3].tolist() == expected[0][0] and wide[0].tolist() == expected[0][1]
    reference = _scalar_reference(1, [1, 2])
    assert first[1, :1].tolist() == reference[0] and wide[1, :2].tolist() == reference[1]
