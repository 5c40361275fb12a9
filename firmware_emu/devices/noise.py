"""Deterministic noise for the device models: the same seed gives the same numbers, in any order.

Two kinds:
- `GridNoise`: white Gaussian noise as a pure function of time, for the analog outputs the ADC may
  evaluate late or out of order. Time is cut into cells of `cell_s`; cell k holds one N(0, 1)
  sample, held over the cell (zero-order hold: the noise is band-limited to about 1/(2 cell_s),
  as a sensor's output filter does). Samples come in blocks of `BLOCK` cells; block b is drawn by
  a numpy Generator seeded with SeedSequence(device seed, spawn_key=(stream id, b)), so a value
  depends only on (seed, stream, t) and never on what was asked before.
- `sequential_generator`: a numpy Generator for a stream whose draws happen in a fixed order
  (GPS epochs, compass measurements, radio bytes): deterministic because the order is.
  `NormalDraws(generator)` hands out its N(0, 1) draws a pair at a time, drawn in blocks.

Stream ids are the first 8 bytes of SHA-256 of the stream's name: stable across runs, platforms
and Python versions (Python's hash() is salted per process and is not used).
"""
from __future__ import annotations

import hashlib
import math

import numpy as np

__all__ = ["stream_id", "GridNoise", "sequential_generator", "GaussMarkov", "NormalDraws"]

BLOCK = 4096        # cells per generated block
_CACHE_BLOCKS = 4   # blocks kept per stream (evaluation is nearly monotonic in time)


def stream_id(name: str) -> int:
    return int.from_bytes(hashlib.sha256(name.encode("utf-8")).digest()[:8], "little")


def _seed_sequence(seed: int, name: str, *extra: int) -> np.random.SeedSequence:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(entropy=seed, spawn_key=(stream_id(name), *extra))


def sequential_generator(seed: int, name: str) -> np.random.Generator:
    """A Generator of its own for stream `name` of a device seeded with `seed`."""
    return np.random.Generator(np.random.PCG64(_seed_sequence(seed, name)))


class GridNoise:
    """`value(t_s)`: std x N(0, 1) held over cells of `cell_s` seconds; t_s >= 0.

    `std` = 0 gives exact zeros without drawing anything.
    """

    __slots__ = ("seed", "name", "std", "cell_s", "_inv_cell", "_blocks", "_order", "_scaled_blocks",
                 "_lo", "_scaled")

    def __init__(self, seed: int, name: str, std: float, cell_s: float) -> None:
        if not (math.isfinite(std) and std >= 0):
            raise ValueError(f"{name}: noise std must be finite and >= 0, got {std!r}")
        if not (math.isfinite(cell_s) and cell_s > 0):
            raise ValueError(f"{name}: noise cell must be a positive time, got {cell_s!r}")
        _seed_sequence(seed, name)      # validates the seed now, not at the first sample
        self.seed = seed
        self.name = name
        self.std = float(std)
        self.cell_s = float(cell_s)
        self._inv_cell = 1.0 / self.cell_s
        self._blocks: dict[int, list[float]] = {}
        self._order: list[int] = []
        # value()'s blocks as std x N(0, 1) (the products it returns), and the one it used last,
        # from cell _lo on: evaluation is nearly monotonic, so most calls index that and return
        self._scaled_blocks: dict[int, list[float]] = {}
        self._lo = -BLOCK
        self._scaled: list[float] = []

    def _block(self, b: int) -> list[float]:
        rng = np.random.Generator(np.random.PCG64(_seed_sequence(self.seed, self.name, b)))
        # a list of Python floats: indexing it is several times cheaper than a numpy array's
        # scalar (the ADC reads ~1000 samples per virtual second); the values are the same
        z = rng.standard_normal(BLOCK).tolist()
        self._blocks[b] = z
        self._order.append(b)
        if len(self._order) > _CACHE_BLOCKS:
            old = self._order.pop(0)
            del self._blocks[old]
            self._scaled_blocks.pop(old, None)
        return z

    def unit(self, t_s: float) -> float:
        """The N(0, 1) sample of the cell holding t_s."""
        if t_s < 0:
            raise ValueError(f"{self.name}: noise asked for negative time {t_s!r}")
        k = int(t_s * self._inv_cell)
        b, i = divmod(k, BLOCK)
        z = self._blocks.get(b)
        if z is None:
            z = self._block(b)
        return z[i]

    def value(self, t_s: float) -> float:
        """std x unit(t_s) (exactly 0.0 for std = 0)."""
        k = int(t_s * self._inv_cell) - self._lo
        if 0 <= k < BLOCK and t_s >= 0:        # the block used last: a hot path of every analog device
            return self._scaled[k]
        std = self.std
        if std == 0.0:
            return 0.0
        if t_s < 0:
            raise ValueError(f"{self.name}: noise asked for negative time {t_s!r}")
        b, i = divmod(int(t_s * self._inv_cell), BLOCK)
        zs = self._scaled_blocks.get(b)
        if zs is None:
            z = self._blocks.get(b)
            if z is None:
                z = self._block(b)
            zs = self._scaled_blocks[b] = [std * x for x in z]
        self._lo = b * BLOCK
        self._scaled = zs
        return zs[i]


class GaussMarkov:
    """First-order Gauss-Markov process (exponentially correlated noise), stepped in time order.

    x(t + dt) = a x(t) + sqrt(1 - a^2) sigma w, a = exp(-dt / tau), w ~ N(0, 1): stationary with
    standard deviation sigma and autocorrelation exp(-|dt| / tau). Starts from the stationary
    distribution (x(0) ~ N(0, sigma^2)), so there is no warm-up transient.
    """

    __slots__ = ("sigma", "tau_s", "_rng", "_x", "_t")

    def __init__(self, rng: np.random.Generator, sigma: float, tau_s: float) -> None:
        if not (math.isfinite(sigma) and sigma >= 0):
            raise ValueError(f"Gauss-Markov sigma must be >= 0, got {sigma!r}")
        if not (math.isfinite(tau_s) and tau_s > 0):
            raise ValueError(f"Gauss-Markov time constant must be > 0, got {tau_s!r}")
        self.sigma = float(sigma)
        self.tau_s = float(tau_s)
        self._rng = rng
        self._x = sigma * float(rng.standard_normal())
        self._t: float | None = None

    def at(self, t_s: float) -> float:
        """The process at t_s (t_s must not go back in time)."""
        if self._t is None:
            self._t = t_s
            return self._x
        dt = t_s - self._t
        if dt < 0:
            raise ValueError(f"Gauss-Markov process asked for t = {t_s!r} before {self._t!r}")
        if dt > 0:
            a = math.exp(-dt / self.tau_s)
            self._x = a * self._x + math.sqrt(1.0 - a * a) * self.sigma * float(self._rng.standard_normal())
            self._t = t_s
        return self._x


class NormalDraws:
    """N(0, 1) draws of a Generator a pair at a time (`pair()`), drawn `block` at once: the same
    numbers in the same order as `generator.standard_normal(2)` call after call (numpy's
    Generator fills an array one draw after another from its bit stream, keeping nothing between
    calls, so a block of n is the next n draws; tests/firmware_emu/devices/test_noise.py checks
    it), without a numpy call per pair. Only for a stream nothing else draws from."""

    __slots__ = ("_rng", "_block", "_z", "_i")

    def __init__(self, generator: np.random.Generator, block: int = 1024) -> None:
        if block < 2 or block % 2:
            raise ValueError(f"NormalDraws: block must be an even number >= 2, got {block!r}")
        self._rng = generator
        self._block = block
        self._z: list[float] = []
        self._i = 0

    def pair(self) -> tuple[float, float]:
        i = self._i
        z = self._z
        if i == len(z):
            z = self._z = self._rng.standard_normal(self._block).tolist()
            i = 0
        self._i = i + 2
        return z[i], z[i + 1]
