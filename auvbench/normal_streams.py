"""Standard normals of many generators, drawn ahead in blocks and handed out in the generators' own order.

The batched env keeps one generator per sub-env so that sub-env ``i`` draws exactly the sensor noise a single env
seeded alike draws (one ``standard_normal()`` per noisy quantity). Drawing them one row at a time costs a Python
call per sub-env per step; :class:`NormalStreams` draws ``block`` values per row at once and hands them out with one
gather for all rows. numpy's ``Generator.standard_normal(n)`` returns the same values as ``n`` scalar calls, so the
values are unchanged. Before a generator is used for anything else (the layout seed of a reset without seed),
:meth:`NormalStreams.release` puts it back where the values handed out so far leave it: the state it had when the
block's fresh values were drawn, advanced by the fresh values taken.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class NormalStreams:
    """Row ``i`` yields the standard normals ``generators[i]`` would give one call at a time.

    ``generators`` is the caller's list and is read at every refill, so a row's generator may be replaced; call
    :meth:`forget` for that row when it is, and :meth:`release` before drawing anything else from it.
    """

    def __init__(self, generators: Sequence[np.random.Generator | None], block: int = 1024) -> None:
        if block < 1:
            raise ValueError(f"block must be at least 1, got {block}")
        self._generators = generators
        self.block = int(block)
        n = len(generators)
        self._buffer: np.ndarray | None = None  # (n, block), allocated on the first take
        self._cursor = np.full(n, self.block, dtype=np.int64)  # == block: nothing drawn ahead
        # A row's generator state when its block's fresh part was drawn, and the block position it stands at
        # (the values before it are the previous block's, left over when the fresh part was drawn).
        self._state_at: list[dict | None] = [None] * n
        self._position_of_state = np.zeros(n, dtype=np.int64)

    def take(self, rows: np.ndarray, counts: np.ndarray) -> np.ndarray:
        """The next ``counts[r]`` normals of each row ``rows[r]``, as a ``(len(rows), max(counts))`` array, zero
        after each row's count. A row may appear once. Blocks grow when a row asks for more than one holds."""
        counts = np.asarray(counts, dtype=np.int64)
        buffer, start = self.reserve(rows, counts)
        rows = np.asarray(rows, dtype=np.int64)
        width = int(counts.max()) if counts.size else 0
        columns = np.arange(width)
        index = np.minimum(start[:, None] + columns, self.block - 1) + (rows * self.block)[:, None]
        values = buffer.reshape(-1)[index]
        values[columns >= counts[:, None]] = 0.0
        return values

    def reserve(self, rows: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hand out the next ``counts[r]`` normals of each row ``rows[r]`` without copying them: returns the
        ``(n, block)`` buffer and where each row's values start in it (``buffer[rows[r], start[r]:][:counts[r]]``,
        valid until the next call). A row may appear once."""
        rows = np.asarray(rows, dtype=np.int64)
        counts = np.asarray(counts, dtype=np.int64)
        width = int(counts.max()) if counts.size else 0
        if width > self.block:
            self._grow(width)
        if self._buffer is None:
            self._buffer = np.zeros((len(self._generators), self.block))
        for row in rows[self._cursor[rows] + counts > self.block]:
            self._refill(int(row))
        start = self._cursor[rows]
        self._cursor[rows] = start + counts
        return self._buffer, start

    def release(self, row: int) -> None:
        """Put row ``row``'s generator where the normals taken so far leave it, and drop the values drawn ahead."""
        state = self._state_at[row]
        if state is not None:
            generator = self._generators[row]
            generator.bit_generator.state = state
            generator.standard_normal(int(self._cursor[row] - self._position_of_state[row]))
        self.forget(row)

    def forget(self, row: int) -> None:
        """Drop row ``row``'s values drawn ahead without touching its generator (it was replaced)."""
        self._state_at[row] = None
        self._cursor[row] = self.block

    def _grow(self, width: int) -> None:
        """Make the blocks hold at least ``width`` values (a layout with many noisy obstacles), putting every
        generator back first."""
        for row in range(len(self._generators)):
            self.release(row)
        self.block = max(width, 2 * self.block)
        self._buffer = None
        self._cursor[:] = self.block

    def _refill(self, row: int) -> None:
        """Keep ``row``'s values not yet taken at the front of its block and draw the rest fresh.

        The fresh values continue the generator's stream right after the kept ones, so the block stays in stream
        order; the caller takes more values than were kept, so a release always starts from the fresh part."""
        kept = self.block - int(self._cursor[row])
        self._buffer[row, :kept] = self._buffer[row, self.block - kept :]
        generator = self._generators[row]
        self._state_at[row] = generator.bit_generator.state
        self._position_of_state[row] = kept
        generator.standard_normal(out=self._buffer[row, kept:])  # the values of standard_normal(block - kept)
        self._cursor[row] = 0
