import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_series(rng, n, d, flat_fraction=0.3):
    """Random walk with flat stretches (std 0 or tiny) mixed in."""
    x = np.cumsum(rng.normal(size=(n, d)), axis=0)
    if n > 4 and flat_fraction > 0:
        for dim in range(d):
            if rng.random() < 0.7:
                a = int(rng.integers(0, n - 2))
                b = min(n, a + int(rng.integers(2, max(3, int(n * flat_fraction)))))
                x[a:b, dim] = x[a, dim] + rng.choice([0.0, 1e-3]) * rng.normal(size=b - a)
    return x
