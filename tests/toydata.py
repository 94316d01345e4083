"""A small synthetic event data set for unit tests (the simulator is tested on its own)."""

import numpy as np

SHAPES = {
    "rise": lambda m: np.r_[np.zeros(m // 2), np.ones(m - m // 2)] * 3.0,
    "bump": lambda m: np.hanning(m) * 4.0,
    "dip": lambda m: -np.hanning(m) * 3.0,
}
DIMS = {"rise": 2, "bump": 0, "dip": 1}


def toy_dataset(seed=0, n=40, d=3, length=(90, 140), n_empty=6, width=14, noise=0.08):
    """Episodes with 0-2 events of the SHAPES classes; returns series, labels, events."""
    rng = np.random.default_rng(seed)
    series, labels, events = [], [], []
    names = list(SHAPES)
    for i in range(n):
        m = int(rng.integers(*length))
        x = rng.normal(0, noise, size=(m, d)) + rng.normal(0, 1, size=d)
        ev = {}
        if i >= n_empty:
            k = 1 + int(rng.integers(0, 2))
            chosen = rng.choice(names, size=k, replace=False)
            slots = np.linspace(10, m - width - 10, k + 1).astype(int)
            for j, c in enumerate(chosen):
                a = int(rng.integers(slots[j], max(slots[j] + 1, slots[j + 1] - width)))
                shape = SHAPES[c](width) * rng.uniform(0.8, 1.2)
                dim = DIMS[c] % d
                if c == "rise":
                    x[a:, dim] += shape[-1]
                    x[a : a + width, dim] += shape - shape[-1]
                else:
                    x[a : a + width, dim] += shape
                ev[str(c)] = [a + width // 2]
        series.append(x)
        labels.append(frozenset(ev))
        events.append(ev)
    return series, labels, events


def bump_pairs(seed=0):
    """Twelve 2-D series of 80 samples; the even ones have a ``bump`` on dimension 1."""
    rng = np.random.default_rng(seed)
    series = []
    for i in range(12):
        x = rng.normal(0, 0.05, size=(80, 2))
        if i % 2 == 0:
            x[30:42, 1] += 5 * np.hanning(12)
        series.append(x)
    labels = [{"bump"} if i % 2 == 0 else set() for i in range(12)]
    return series, labels
