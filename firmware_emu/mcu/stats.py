"""Run statistics: per interrupt source and for the CPU, measured from the run itself."""
from dataclasses import asdict, dataclass


class LatencyHistogram(dict):
    """Exact histogram {cycles: count}: bounded by the number of distinct latencies, exact p99.

    `h[v] += 1` adds a sample (the CPU does it at each ISR entry: a missing value counts 0); the
    count, sum, min and max are derived from the histogram when asked for."""
    __slots__ = ()

    def __missing__(self, v):
        return 0

    def add(self, v):
        self[v] += 1

    @property
    def counts(self):
        return self

    @property
    def n(self):
        return sum(self.counts.values())

    @property
    def total(self):
        return sum(v * k for v, k in self.counts.items())

    @property
    def min(self):
        return min(self.counts) if self.counts else None

    @property
    def max(self):
        return max(self.counts) if self.counts else None

    def percentile(self, p):
        """Smallest value v with at least p % of the samples <= v (nearest-rank)."""
        n = self.n
        if not n:
            return None
        rank = max(1, -(-n * p // 100))
        seen = 0
        for v in sorted(self.counts):
            seen += self.counts[v]
            if seen >= rank:
                return v
        return self.max

    @property
    def mean(self):
        n = self.n
        return self.total / n if n else None


@dataclass(frozen=True)
class SourceStats:
    name: str
    irq: int
    count: int                    # ISR entries (body started)
    latency_min_cycles: int | None   # flag set -> first ISR instruction
    latency_mean_cycles: float | None
    latency_p99_cycles: int | None
    latency_max_cycles: int | None
    service_cycles_total: int     # CPU cycles spent in this ISR (entry + body + RETFIE, nested excluded)
    service_cycles_max: int
    max_nesting: int              # deepest interrupt nesting level seen while this ISR ran (1 = not nested)
    missed: int                   # flag set again while still pending
    cpu_load: float               # service cycles / elapsed cycles


@dataclass(frozen=True)
class MCUStats:
    elapsed_cycles: int
    fcy_hz: int
    idle_cycles: int
    main_cycles: int
    cpu_load: float               # 1 - idle share
    idle_share: float
    max_nesting: int
    sources: dict                 # name -> SourceStats (only sources that fired or have an ISR)

    def to_dict(self):
        d = asdict(self)
        return d
