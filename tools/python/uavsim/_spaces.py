"""Action and observation spaces: gymnasium's when it is installed, else two small stand-ins with
the parts of their interface an environment loop uses (n / shape / dtype, sample(), contains(),
seed())."""
import numpy as np

try:  # pragma: no cover - depends on what is installed
    from gymnasium.spaces import Box, Discrete  # noqa: F401
    SPACES_FROM = "gymnasium"
except ImportError:  # pragma: no cover
    SPACES_FROM = "uavsim"

    class Discrete:
        """{0, 1, ..., n-1}"""

        def __init__(self, n, seed=None):
            if int(n) < 1:
                raise ValueError(f"Discrete: n must be >= 1, got {n}")
            self.n = int(n)
            self.shape = ()
            self.dtype = np.dtype(np.int64)
            self.seed(seed)

        def seed(self, seed=None):
            self.np_random = np.random.default_rng(seed)
            return [seed]

        def sample(self):
            return int(self.np_random.integers(self.n))

        def contains(self, x):
            if isinstance(x, (bool, np.bool_)):
                return False
            if isinstance(x, (int, np.integer)):
                return 0 <= int(x) < self.n
            if isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
                return 0 <= int(x) < self.n
            return False

        __contains__ = contains

        def __repr__(self):
            return f"Discrete({self.n})"

        def __eq__(self, other):
            return isinstance(other, Discrete) and other.n == self.n

    class Box:
        """a box in R^shape, bounds low..high (may be infinite)"""

        def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
            self.dtype = np.dtype(dtype)
            if shape is None:
                shape = np.shape(low)
            self.shape = tuple(int(s) for s in shape)
            self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
            self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
            self.seed(seed)

        def seed(self, seed=None):
            self.np_random = np.random.default_rng(seed)
            return [seed]

        def sample(self):
            # uniform where bounded, normal where unbounded (as gymnasium does)
            lo, hi = self.low.astype(np.float64), self.high.astype(np.float64)
            out = self.np_random.normal(size=self.shape)
            both = np.isfinite(lo) & np.isfinite(hi)
            out[both] = self.np_random.uniform(lo[both], hi[both])
            only_lo = np.isfinite(lo) & ~np.isfinite(hi)
            out[only_lo] = lo[only_lo] + self.np_random.exponential(size=int(only_lo.sum()))
            only_hi = ~np.isfinite(lo) & np.isfinite(hi)
            out[only_hi] = hi[only_hi] - self.np_random.exponential(size=int(only_hi.sum()))
            return out.astype(self.dtype)

        def contains(self, x):
            x = np.asarray(x)
            return (x.shape == self.shape and x.dtype.kind in "fiu"
                    and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

        __contains__ = contains

        def __repr__(self):
            return f"Box({self.shape}, {self.dtype})"
