"""pairwise_sum adds in np.sum's order: the same float64 to the last bit."""

from __future__ import annotations

import numpy as np
import pytest

from sila_core.util.exact_sum import pairwise_sum


def test_pairwise_sum_is_np_sum_to_the_last_bit() -> None:
    rng = np.random.default_rng(0)
    for n in range(0, 129):
        for _ in range(20):
            # Magnitudes over ten decades, so that the order of additions shows in the last bits.
            x = rng.normal(size=n + 3) * 10.0 ** rng.uniform(-5, 5, size=n + 3)
            assert pairwise_sum(x, 3, n) == np.sum(x[3:3 + n]), n
    x = np.array([1e16, 1.0, -1e16, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])  # a plain left-to-right loop gives 6.0
    assert pairwise_sum(x, 0, x.size) == np.sum(x) != sum(x.tolist())
    with pytest.raises(ValueError, match="more than 128"):
        pairwise_sum(np.zeros(129), 0, 129)
