"""Copy chosen rows of several mjData arrays into one flat buffer, in one numpy call.

A display frame needs rows of eight mjData arrays (tendon lengths, site and body poses,
constraint forces). Copied one array at a time that is eight numpy calls a frame, ~25 us right
after mj_step has pushed the arrays out of the caches. mjData's arrays are views into memory
that MuJoCo allocates once for the MjData's lifetime, so a single float64 view spanning them
all, indexed with precomputed element offsets, copies every row with one `np.take`. Only the
offsets of the chosen elements are ever read, so the view is safe whatever lies between arrays.
"""

from __future__ import annotations

import ctypes

import mujoco
import numpy as np

_DOUBLE = np.dtype(np.float64)


class MjDataGather:
    """`gather(out)` copies rows of mjData arrays into the flat array `out`, field after field.

    fields: (name, mjData attribute, row indices); `shapes[name]` is the shape of each field's
    part of `out` (rows, then the array's trailing dimensions), in the order given.
    """

    def __init__(self, data: mujoco.MjData, fields: list[tuple[str, str, np.ndarray]]):
        self._data = data  # keeps the memory the view below points into alive
        self.shapes: dict[str, tuple[int, ...]] = {}
        arrays, rows = [], []
        for name, attribute, index in fields:
            array = getattr(data, attribute)
            index = np.asarray(index, dtype=np.intp)
            self.shapes[name] = (len(index),) + array.shape[1:]
            arrays.append(array)
            rows.append(index)
        self.size = sum(int(np.prod(shape)) for shape in self.shapes.values())
        flat = [a.dtype == _DOUBLE and a.flags.c_contiguous for a in arrays]
        base = min(a.ctypes.data for a in arrays)
        if all(flat) and all((a.ctypes.data - base) % 8 == 0 for a in arrays):
            offsets = []
            for array, index in zip(arrays, rows):
                width = int(np.prod(array.shape[1:]))
                start = (array.ctypes.data - base) // 8
                offsets.append((start + index[:, None] * width + np.arange(width)).reshape(-1))
            self._offsets = np.concatenate(offsets).astype(np.intp)
            span = int(self._offsets.max()) + 1
            self._view = np.ctypeslib.as_array((ctypes.c_double * span).from_address(base))
        else:  # not laid out as expected: one copy per array
            self._view = None
            self._parts = list(zip(arrays, rows))

    def __call__(self, out: np.ndarray) -> None:
        if self._view is not None:
            np.take(self._view, self._offsets, out=out)
        else:
            out[:] = np.concatenate([np.take(a, i, axis=0).reshape(-1) for a, i in self._parts])
