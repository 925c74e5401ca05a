"""np.sum's order of additions, for numba kernels that must give numpy's numbers to the last bit.

numpy adds a contiguous float64 run pairwise: under 8 values one by one; up to 128 in 8 running
partial sums combined as ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7)), then the remainder;
longer runs split in two at a multiple of 8 (not done here: a recursive kernel does not survive
numba's cache, and SiLa's runs are 15 to a few dozen values). A plain loop rounds differently.
"""

from __future__ import annotations

from numba import njit

_BLOCK = 128


@njit(cache=True, fastmath=False)
def pairwise_sum(a, start, n):  # noqa: ANN001, ANN201
    """np.sum(a[start:start + n]) for a 1-D float64 array, n <= 128."""
    if n > _BLOCK:
        raise ValueError("pairwise_sum: more than 128 values")
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[start + i]
        return res
    r0, r1, r2, r3 = a[start], a[start + 1], a[start + 2], a[start + 3]
    r4, r5, r6, r7 = a[start + 4], a[start + 5], a[start + 6], a[start + 7]
    i = 8
    while i < n - n % 8:
        r0 += a[start + i]
        r1 += a[start + i + 1]
        r2 += a[start + i + 2]
        r3 += a[start + i + 3]
        r4 += a[start + i + 4]
        r5 += a[start + i + 5]
        r6 += a[start + i + 6]
        r7 += a[start + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[start + i]
        i += 1
    return res
