"""Pseudo-terminals in raw mode that survive their peer, and the bench's ends of a Wire."""
import os
import termios
import time

import pytest
import serial

from firmware_emu.bench.kernel.line import LineReceiver, LineSender
from firmware_emu.bench.ends.pty_port import PtyPort
from firmware_emu.mcu import Wire

FCY = 7_372_800


def _read_all(port, want, timeout_s=2.0):
    out = bytearray()
    deadline = time.monotonic() + timeout_s      # a test's own deadline, not virtual time
    while len(out) < want and time.monotonic() < deadline:
        out += port.read(want - len(out))
    return bytes(out)


def test_pty_is_raw_and_eight_bit_clean_both_ways():
    p = PtyPort("radio")
    try:
        peer = serial.Serial(p.path, 115200, timeout=1)
        data = bytes(range(256)) * 4           # every byte, including ^C, ^D, ^S, CR, LF
        p.write(data)
        assert _read_all(peer, len(data)) == data
        peer.write(data)
        peer.flush()
        got = bytearray()
        deadline = time.monotonic() + 2
        while len(got) < len(data) and time.monotonic() < deadline:
            got += p.read()
        assert bytes(got) == data, "no echo, no line editing, no CR/LF translation"
        attrs = termios.tcgetattr(p._slave)
        assert not attrs[3] & termios.ECHO and not attrs[3] & termios.ICANON
        peer.close()
    finally:
        p.close()


def test_a_peer_can_close_and_reopen_the_pty_without_hurting_the_bench():
    p = PtyPort("radio")
    try:
        for i in range(3):
            peer = serial.Serial(p.path, 115200, timeout=1)
            msg = f"hello {i}".encode()
            p.write(msg)
            assert _read_all(peer, len(msg)) == msg
            peer.close()
            # with no peer: writes and reads neither fail nor block
            p.write(b"nobody listens")
            assert p.read() == b""
            _settle(p)
            termios.tcflush(p._slave, termios.TCIFLUSH)   # what the peer missed, for the next loop
    finally:
        p.close()


def _settle(port, timeout_s=2.0):
    """Wait until the kernel has moved what was written into the slave's input queue (it does
    so from a work queue, so FIONREAD lags a write by up to a scheduling delay under load)."""
    deadline = time.monotonic() + timeout_s
    last = port.unread()
    while time.monotonic() < deadline:
        time.sleep(0.005)
        now = port.unread()
        if now == last:
            return
        last = now


def test_bytes_nobody_reads_are_dropped_not_delivered_stale():
    p = PtyPort("camera", max_unread=1000)
    try:
        for _ in range(10):
            p.write(b"x" * 400)                # 4000 bytes, nobody reading
            _settle(p)                          # the bench writes every 2 ms: the kernel keeps up
        assert p.dropped_bytes >= 2000
        assert p.unread() <= 1400, "at most max_unread + one write are ever waiting"
        peer = os.open(p.path, os.O_RDWR | os.O_NOCTTY)
        try:
            assert len(os.read(peer, 10000)) <= 1400
        finally:
            os.close(peer)
    finally:
        p.close()


def test_line_receiver_hands_over_a_byte_when_its_stop_bit_ends():
    w = Wire("w", FCY)
    rx = LineReceiver(w, 115200)
    w.send_bytes(1000, b"ab", 115200)         # 640 cycles per frame at 115200
    assert rx.take(1639) == b""
    assert rx.take(1640) == b"a"
    assert rx.take(2279) == b""
    assert rx.take(2280) == b"b"
    assert rx.next_end() is None


def test_a_retracted_frame_never_reaches_the_far_end():
    w = Wire("w", FCY)
    rx = LineReceiver(w, 115200)
    w.send_bytes(0, b"abc", 115200)
    w.retract(640)                            # the transmitter was reset after "a" started
    assert rx.take(10_000) == b"a"
    assert rx.retracted == 2


def test_a_frame_at_another_baud_is_counted_when_it_completes():
    w = Wire("w", FCY)
    rx = LineReceiver(w, 115200)
    w.send(0, 0x55, 57600)
    w.send(2000, 0x56, 115200)
    assert rx.baud_mismatches == 0            # nothing has reached this end yet
    assert rx.take(10_000) == b"\x55\x56"
    assert rx.baud_mismatches == 1


def test_line_sender_queues_bytes_back_to_back_behind_the_line():
    w = Wire("w", FCY)
    starts = []
    w.connect(lambda f: starts.append(f.start_cycle))
    tx = LineSender(w, 115200)
    assert tx.send(100, b"ab") == 100 + 2 * 640
    tx.send(200, b"c")                        # the line is busy until 1380: c waits
    assert starts == [100, 740, 1380]
    tx.send(5000, b"d")
    assert starts[-1] == 5000


@pytest.mark.parametrize("baud, cycles", [(115200, 640), (57600, 1280)])
def test_frame_lengths_are_ten_bit_times(baud, cycles):
    assert LineSender(Wire("w", FCY), baud).frame_cycles == cycles
