"""Where a sweep's flights run: a local process pool (concurrent.futures) or a Dask cluster
(dask.distributed). The runner (runner.py) uses either through the same small surface:

    engine.capacity                 how many flights to keep in flight now
    engine.submit(fn, *args)        -> a future
    engine.wait(futures, timeout_s) -> the futures done (first completed, or none by the timeout)
    engine.outcome(future)          -> fn's return value, or raises WorkerLost
    engine.close(cancel=...)        stop; cancel=True drops what is in flight (again: nothing)

Local (`--workers N`, default every core): a ProcessPoolExecutor of N spawned processes, each
ignoring SIGINT (Ctrl-C is the runner's: it keeps the finished rows and ends the pool). The
runner keeps N flights in flight, one per worker. If a worker process dies (killed, out of
memory) the pool is broken and every flight in it raises WorkerLost; the pool is made again
and those flights are flown again one at a time, so that the one that kills its worker is
found: a second loss while flying alone is final (an error row), the others fly on.

Dask (`--scheduler tcp://HOST:PORT`): a distributed.Client on a scheduler the user started
(`dask scheduler`; `dask worker ADDRESS --nthreads 1 --nworkers N` on each machine, with this
package installed, and the profiler off: NO_PROFILER). Dask moves the flights of a lost worker to the others by itself; a flight
whose workers died `distributed.scheduler.allowed-failures` times (3) is KilledWorker: final.
The capacity is twice the cluster's threads, so no worker waits for the next flight.
`DaskEngine.local(n)` makes a LocalCluster of n one-thread worker processes on 127.0.0.1 (the
tests and benchmarks/bench_sweep.py).
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import time

from .flight import one_line

__all__ = ["WorkerLost", "LocalEngine", "DaskEngine", "EngineError", "default_workers"]


class WorkerLost(Exception):
    """The process flying a flight went away. `final`: do not fly it again (an error row)."""

    def __init__(self, message: str, final: bool):
        super().__init__(message)
        self.final = final


class EngineError(Exception):
    """The engine itself cannot go on (a scheduler that went away): the sweep stops, keeping
    its finished rows."""


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:          # not on Linux
        return os.cpu_count() or 1


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalEngine:
    name = "local"

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"--workers: must be >= 1, got {workers}")
        self.workers = workers
        self._pool = None
        self._suspects: set = set()      # flights that were in a broken pool, not yet flown alone
        self._submitted: dict = {}       # future -> (fn, args)

    def _ensure_pool(self):
        if self._pool is None:
            self._pool = cf.ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                                initializer=_ignore_sigint)
        return self._pool

    @property
    def capacity(self) -> int:
        return 1 if self._suspects else self.workers

    def describe(self) -> str:
        return f"{self.workers} local worker process{'es' if self.workers != 1 else ''}"

    def submit(self, fn, *args, key: str | None = None):
        pool = self._ensure_pool()
        fut = pool.submit(fn, *args)
        self._submitted[fut] = (key, pool)
        return fut

    def wait(self, futures, timeout_s: float):
        done, _ = cf.wait(futures, timeout=timeout_s, return_when=cf.FIRST_COMPLETED)
        return done

    def outcome(self, future):
        key, pool = self._submitted.pop(future, (None, None))
        try:
            result = future.result()
        except cf.process.BrokenProcessPool:
            alone = key in self._suspects
            if pool is self._pool:          # (not a new pool made since this one broke)
                self._drop_pool()
            if alone:
                self._suspects.discard(key)
                raise WorkerLost("worker process died while flying this point alone (killed, or "
                                 "out of memory)", final=True) from None
            self._suspects.add(key)
            raise WorkerLost("a worker process died; flying this point again", final=False) from None
        except Exception as e:      # noqa: BLE001 - fly() returns its own failures: this is the pool's
            raise EngineError(f"local pool: {one_line(e)}") from None
        self._suspects.discard(key)
        return result

    def _drop_pool(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

    def close(self, cancel: bool = False) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if cancel:
            procs = list(getattr(pool, "_processes", {}).values())   # running flights: end them
            pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                if p.is_alive():
                    p.terminate()
            for p in procs:
                p.join(5)
        else:
            pool.shutdown(wait=True)


# A Dask worker samples its task thread's stack every 10 ms for the dashboard's profile; for a
# flight, pure Python holding the GIL, that cost 15-25 % more CPU per flight here
# (benchmarks/bench_sweep.py's CPU ratio); workers you start: DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False
NO_PROFILER = {"distributed.worker.profile.enabled": False}


class DaskEngine:
    name = "dask"

    def __init__(self, address: str | None = None, *, client=None, cluster=None,
                 connect_timeout_s: float = 10.0):
        from distributed import Client
        self._cluster = cluster
        if client is not None:
            self.client = client
        else:
            try:
                self.client = Client(address, timeout=connect_timeout_s)
            except (OSError, TimeoutError, ValueError) as e:
                raise EngineError(f"--scheduler {address}: cannot connect ({' '.join(str(e).split())})") from None
        self.address = self.client.scheduler.address
        self._threads = (0, -1.0)           # (threads, when asked): the scheduler is asked once a second
        self._closed = False

    @classmethod
    def local(cls, n_workers: int) -> "DaskEngine":
        """A LocalCluster of `n_workers` processes of one thread each, on 127.0.0.1 only, without
        the workers' statistical profiler (NO_PROFILER)."""
        import dask
        from distributed import Client, LocalCluster
        with dask.config.set(NO_PROFILER):
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
        return cls(client=Client(cluster), cluster=cluster)

    def threads(self) -> int:
        n, at = self._threads
        now = time.monotonic()
        if now - at > 1.0:
            n = sum(self.client.nthreads().values())
            self._threads = (n, now)
        return n

    @property
    def capacity(self) -> int:
        return max(2, 2 * self.threads())

    def describe(self) -> str:
        n = self.client.nthreads()
        return f"Dask scheduler {self.address} ({len(n)} workers, {sum(n.values())} threads)"

    def submit(self, fn, *args, key: str | None = None):
        # pure=False with our own key: two sweeps asking for the same flight may share it; a
        # flight is never cached beyond its future
        return self.client.submit(fn, *args, key=None if key is None else f"airship-flight-{key}",
                                  pure=False, retries=0)

    def wait(self, futures, timeout_s: float):
        from distributed import wait
        try:
            done, _ = wait(list(futures), timeout=timeout_s, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return set()
        return done

    def outcome(self, future):
        from distributed import KilledWorker
        try:
            return future.result()
        except KilledWorker as e:
            raise WorkerLost(f"KilledWorker: the workers flying this point died ({' '.join(str(e).split())})",
                             final=True) from None
        except Exception as e:      # noqa: BLE001 - fly() returns its own failures: this is the cluster's
            raise EngineError(f"Dask: {one_line(e)} (did the scheduler restart, or go away?)") from None

    def close(self, cancel: bool = False) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if cancel:
                self.client.cancel(list(self.client.futures.values()), force=True)
        finally:
            self.client.close()
            if self._cluster is not None:
                self._cluster.close()
