"""Space descriptions with Gymnasium's interface (shape, dtype, contains, sample, seed), without
depending on Gymnasium. A user's wrapper can convert them: Discrete(n) -> gymnasium.spaces.Discrete(n),
Box(low, high, shape, dtype) -> gymnasium.spaces.Box(low, high, shape, dtype)."""

import numpy as np


class Space:
    def __init__(self, shape, dtype):
        self.shape = None if shape is None else tuple(shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._rng = np.random.default_rng(0)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    @property
    def np_random(self):
        return self._rng

    def __contains__(self, x):
        return self.contains(x)


class Discrete(Space):
    """Integers start .. start + n - 1 (the primitive actions: env.action_names)."""

    def __init__(self, n, start=0):
        super().__init__((), np.int64)
        self.n = int(n)
        self.start = int(start)

    def sample(self, mask=None):
        return int(self.start + self._rng.integers(self.n))

    def contains(self, x):
        if isinstance(x, (bool, np.bool_)):
            return False
        if isinstance(x, (int, np.integer)) or (isinstance(x, np.ndarray) and x.shape == ()
                                                and np.issubdtype(x.dtype, np.integer)):
            return self.start <= int(x) < self.start + self.n
        return False

    def __repr__(self):
        return f"Discrete({self.n})" if self.start == 0 else f"Discrete({self.n}, start={self.start})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and (self.n, self.start) == (other.n, other.start)


class Box(Space):
    """An array of `shape` with values in [low, high] (observations: grid feature rows 0/1,
    kitchen RGB crops 0..255)."""

    def __init__(self, low, high, shape, dtype):
        super().__init__(shape, dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)

    def sample(self, mask=None):
        return self._rng.integers(self.low, self.high, endpoint=True, size=self.shape).astype(
            self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            return False
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    def __repr__(self):
        return f"Box({self.low.flat[0]}, {self.high.flat[0]}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


class Text(Space):
    """Subgoals in the paper's notation for macro steps ("Open(door_red)"): contains() parses
    the text against the domain; sample() returns one true atom of a random entity/predicate."""

    def __init__(self, domain):
        super().__init__(None, None)
        self.domain = domain

    def contains(self, x):
        from ._core import Error, Goal
        if isinstance(x, Goal):
            return x.domain.name == self.domain.name
        if not isinstance(x, str):
            return False
        try:
            self.domain.parse_goal(x)
            return True
        except Error:
            return False

    def sample(self, mask=None):
        d = self.domain
        classes = np.full((d.num_entities, d.num_predicates), 2, dtype=np.uint8)
        p = int(self._rng.integers(d.num_predicates))
        # Unary predicates take an object entity, binary ones an ordered pair of two different
        # objects (the parser refuses "On(x, x)").
        n = d.num_objects
        if d.predicate_arities[p] == 1 or n < 2:
            e = int(self._rng.integers(n))
        else:
            a = int(self._rng.integers(n))
            b = int(self._rng.integers(n - 1))
            e = n + a * n + (b + (b >= a))
        classes[e, p] = 1
        return d.goal_from_classes(classes)

    def __repr__(self):
        return f"Text(goals of '{self.domain.name}')"


class Dict(Space):
    """A dict of spaces."""

    def __init__(self, spaces):
        super().__init__(None, None)
        self.spaces = dict(spaces)

    def sample(self, mask=None):
        return {k: s.sample() for k, s in self.spaces.items()}

    def contains(self, x):
        return (isinstance(x, dict) and x.keys() == self.spaces.keys()
                and all(s.contains(x[k]) for k, s in self.spaces.items()))

    def __getitem__(self, k):
        return self.spaces[k]

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k}: {s}" for k, s in self.spaces.items()) + ")"
