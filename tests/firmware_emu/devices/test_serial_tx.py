"""SerialTransmitter: start cycles, backlog and baud changes, against the plain float sum the
transmitter is defined by (whole-cycle frames take an integer shortcut that must agree)."""
import math

import pytest

from firmware_emu.devices.serial_tx import SerialTransmitter
from firmware_emu.mcu.scheduler import Scheduler
from firmware_emu.mcu.wire import Wire

FCY = 7_372_800


def reference_starts(t: float, n: int, step: float) -> list[int]:
    """The definition: back to back from ceil(t), each start the rounded running float sum."""
    t = float(math.ceil(t - 1e-9))
    out = []
    for _ in range(n):
        out.append(round(t))
        t += step
    return out


@pytest.mark.parametrize("baud", [115200, 57600, 4800, 100000, 76543])
def test_start_cycles_are_the_rounded_float_sums_at_any_baud(baud):
    """115200, 57600 and 4800 give whole-cycle frames (640, 1280, 15360 cycles); 100000 and
    76543 do not, and take the float path."""
    sched = Scheduler(FCY)
    wire = Wire("w", FCY)
    reader = wire.reader()
    tx = SerialTransmitter(wire, sched, baud)
    step = wire.frame_cycles(baud)
    free = 0.0
    expected = []
    for k, (earliest, n) in enumerate([(0, 20), (100, 3), (10**6, 140), (10**6 + 5, 1), (2 * 10**7 + 0.4, 17)]):
        first = tx.send(bytes(range(n)), earliest)
        want = reference_starts(max(float(earliest), free), n, step)
        assert first == want[0]
        expected += want
        free = _float_end(want[0], n, step)
    got = [f[0] for f in frames_of(reader.take(None))]
    assert got == expected and all(type(c) is int for c in got)


def frames_of(runs) -> list[tuple[int, int, float]]:
    """A reader's runs [(starts, data, baud)] as (start cycle, byte, baud) per frame."""
    return [(s, b, baud) for starts, data, baud in runs for s, b in zip(starts, data)]


def _float_end(first: int, n: int, step: float) -> float:
    t = float(first)
    for _ in range(n):
        t += step
    return t


def test_backlog_counts_the_bytes_not_started_and_a_baud_change_resends_them():
    sched = Scheduler(FCY)
    wire = Wire("w", FCY)
    reader = wire.reader()
    tx = SerialTransmitter(wire, sched, 115200)
    tx.send(bytes(range(10)))                     # starts 0, 640, ..., 5760
    sched.run_until(641)                          # bytes 0 and 1 have started
    assert tx.backlog() == 8
    tx.set_baud(57600)
    # byte 1 ends at 1280 at the old rate; the 8 waiting bytes follow at 1280 cycles each
    frames = frames_of(reader.take(None))
    assert [f[1] for f in frames] == list(range(10))
    assert [f[0] for f in frames[2:]] == [1280 + 1280 * k for k in range(8)]
    assert all(f[2] == 57600 for f in frames[2:])
    assert tx.bytes_sent == 10 and tx.backlog() == 8


def test_a_long_run_keeps_only_what_has_not_started():
    sched = Scheduler(FCY)
    wire = Wire("w", FCY)
    tx = SerialTransmitter(wire, sched, 115200)
    for k in range(3000):                          # 60 000 bytes, 2 s of a 115200 line per 4 s
        sched.run_until(k * 25_000)
        tx.send(bytes(20))
        assert tx.backlog() <= 40
    assert len(tx._starts) < 5000                  # dropped in chunks, never the whole history
