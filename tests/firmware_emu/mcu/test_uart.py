"""UART facts (DS70135 sec 17; FRM sec 19; REFERENCE.md sec 2)."""
import pytest

from firmware_emu.mcu import IDLE, MCU, Wire
from tests.firmware_emu.mcu.conftest import make_mcu

BRG_115200, BRG_57600 = 3, 7
FCY = 7_372_800


def _uart_mcu(brg=BRG_115200, sta=0x0400, n=1):
    m = make_mcu()
    m.sfr.write(f"U{n}BRG", brg)
    m.sfr.write(f"U{n}MODE", 0x8000)
    m.sfr.write(f"U{n}STA", sta)
    return m


@pytest.mark.parametrize("brg,baud", [(BRG_115200, 115200), (BRG_57600, 57600)])
def test_baud_rate_formula_gives_exact_thesis_rates(brg, baud):
    # baud = Fcy / (16 (BRG + 1)) (DS70135 sec 17), measured on the model: back-to-back 8N1 frames
    # start exactly 10 bit times = 10 Fcy / baud cycles apart (integer cycles: no tolerance), the
    # wire says that baud, and bytes sent at it are received without a framing error.
    m = _uart_mcu(brg=brg)
    tx, rx = Wire("tx", FCY), Wire("rx", FCY)
    frames = []
    tx.connect(frames.append)
    m.uart1.connect(tx=tx, rx=rx)
    for b in b"UUU":
        m.sfr.write("U1TXREG", b)
    starts = [f.start_cycle for f in frames]
    assert [b - a for a, b in zip(starts, starts[1:])] == [10 * FCY // baud] * 2
    assert 10 * FCY % baud == 0 and {f.baud for f in frames} == {baud}
    end = rx.send_bytes(100, b"\x00\xa5\xff", baud)
    m.run_until(end + 10)
    assert [m.sfr.read("U1RXREG") for _ in range(3)] == [0x00, 0xA5, 0xFF]
    assert m.uart1.rx_framing_errors == 0


def test_a_tx_byte_takes_10_x_16_x_brg_plus_1_cycles_back_to_back():
    m = _uart_mcu()
    wire = Wire("tx", FCY)
    frames = []
    wire.connect(frames.append)
    m.uart1.connect(tx=wire)
    m.run_until(1000)
    for b in b"ABCDE":
        m.sfr.write("U1TXREG", b)
    assert [f.start_cycle for f in frames] == [1000 + k * 640 for k in range(5)]   # 10 x 16 x 4
    assert [f.byte for f in frames] == list(b"ABCDE") and frames[0].baud == 115200
    assert m.sfr.U1STA.UTXBF == 1 and m.sfr.U1STA.TRMT == 0     # shift register + 4 queued
    m.run_until(1000 + 640)
    assert m.sfr.U1STA.UTXBF == 0
    m.run_until(1000 + 5 * 640 - 1)
    assert m.sfr.U1STA.TRMT == 0
    m.run_until(1000 + 5 * 640)
    assert m.sfr.U1STA.TRMT == 1


def test_write_to_a_full_tx_buffer_is_lost_and_counted():
    m = _uart_mcu()
    for b in range(6):
        m.sfr.write("U1TXREG", b)
    assert m.uart1.tx_overflows == 1


def test_busy_wait_on_utxbf_is_one_event_and_resumes_when_a_slot_frees():
    m = MCU()
    wire = Wire("tx", FCY)
    frames = []
    wire.connect(frames.append)
    m.uart1.connect(tx=wire)
    done = []

    def main():
        m.sfr.U1BRG = BRG_115200
        m.sfr.U1MODE = 0x8000
        m.sfr.U1STA = 0x0400
        for b in range(8):
            yield m.uart1.tx_not_full          # while (U1STAbits.UTXBF);
            m.uart1.write_byte(b)
        done.append(m.now)
        while True:
            yield IDLE
    m.load(main)
    m.power_on()
    m.run_until(20_000)
    # bytes 0..4 go at once (shift register + 4-deep FIFO); byte 5 waits for byte 1's start, etc.
    assert done == [3 * 640]
    assert [f.start_cycle for f in frames] == [k * 640 for k in range(8)]


def test_rx_byte_arrives_at_the_stop_bit_sample_and_raises_u1rxif():
    m = _uart_mcu()
    wire = Wire("rx", FCY)
    m.uart1.connect(rx=wire)
    wire.send(100, 0x5A, 115200)
    m.run_until(100 + 9 * 64 + 9 * 4 - 1)       # stop bit sampled at 16x tick 9 of bit 9
    assert m.sfr.U1STA.URXDA == 0 and m.sfr.U1STA.RIDLE == 0
    m.run_until(100 + 9 * 64 + 9 * 4)
    assert m.sfr.U1STA.URXDA == 1 and m.irq["U1RX"].flag == 1
    assert m.sfr.read("U1RXREG") == 0x5A and m.sfr.U1STA.URXDA == 0


def test_fifth_byte_into_a_full_rx_fifo_sets_oerr_and_reception_stops_until_cleared():
    m = _uart_mcu()
    wire = Wire("rx", FCY)
    m.uart1.connect(rx=wire)
    end = wire.send_bytes(0, bytes([1, 2, 3, 4, 5, 6]), 115200)
    m.run_until(end + 100)
    assert m.sfr.U1STA.OERR == 1 and m.uart1.rx_overruns == 1
    assert [m.sfr.read("U1RXREG") for _ in range(4)] == [1, 2, 3, 4]   # the 6th was not received
    wire.send(end + 200, 7, 115200)
    m.run_until(end + 200 + 700)
    assert m.sfr.U1STA.URXDA == 0                # still stopped: OERR set
    m.sfr.U1STA.OERR = 0                         # clearing OERR empties the FIFO and restarts
    wire.send(end + 2000, 8, 115200)
    m.run_until(end + 3000)
    assert m.sfr.U1STA.OERR == 0 and m.sfr.read("U1RXREG") == 8


@pytest.mark.parametrize("mismatch,ok", [(0.00, True), (0.03, True), (-0.03, True), (0.045, True),
                                         (0.07, False), (-0.07, False), (0.12, False)])
def test_baud_mismatch_beyond_about_5_percent_gives_framing_errors(mismatch, ok):
    # Tolerance: the stop-bit sample at 9.5 receiver bit times must fall in the sender's stop bit,
    # [9, 10) sender bits -> 0.947 < T_rx/T_tx < 1.053, i.e. about +-5 % (module docstring).
    m = _uart_mcu()
    wire = Wire("rx", FCY)
    m.uart1.connect(rx=wire)
    data = bytes([0x55, 0x00, 0xFF, 0x0F, 0x80, 0x01, 0xAA, 0x33])
    baud = 115200 * (1 + mismatch)
    t = 0
    got = []
    for b in data:
        wire.send(t, b, baud)
        t += 2000                              # idle gaps: each frame is judged on its own
        m.run_until(t - 10)
        ferr = m.sfr.U1STA.FERR
        got.append((m.sfr.read("U1RXREG"), ferr))
    if ok:
        assert got == [(b, 0) for b in data]
    else:
        assert any(f for _, f in got) or [b for b, _ in got] != list(data)


def test_back_to_back_frames_7_percent_slow_sender_read_a_zero_stop_bit():
    m = _uart_mcu()
    wire = Wire("rx", FCY)
    m.uart1.connect(rx=wire)
    # slower sender: the receiver's stop sample lands in the sender's bit 8 (the MSB); 0x00 -> FERR
    wire.send(0, 0x00, 115200 * 0.93)
    m.run_until(2000)
    assert m.sfr.U1STA.FERR == 1 and m.uart1.rx_framing_errors == 1


@pytest.mark.parametrize("urxisel,n_for_flag", [(0, 1), (1, 1), (2, 3), (3, 4)])
def test_urxisel_sets_the_flag_at_1_3_or_4_words(urxisel, n_for_flag):
    m = _uart_mcu(sta=0x0400 | urxisel << 6)
    wire = Wire("rx", FCY)
    m.uart1.connect(rx=wire)
    for k in range(4):
        wire.send(k * 640, k, 115200)
        m.run_until(k * 640 + 640)
        assert m.irq["U1RX"].flag == (1 if k + 1 >= n_for_flag else 0)


def test_utxisel_1_interrupts_when_the_buffer_empties():
    m = _uart_mcu(sta=0x8400)
    m.irq.clear_flag(m.irq["U1TX"])   # set by UTXEN (empty buffer)
    for b in range(3):
        m.sfr.write("U1TXREG", b)
    m.run_until(2 * 640 - 1)
    assert m.irq["U1TX"].flag == 0
    m.run_until(2 * 640)                  # the 3rd byte moves to the shift register: buffer empty
    assert m.irq["U1TX"].flag == 1


def test_only_8n1_is_modelled():
    m = make_mcu()
    with pytest.raises(ValueError, match="8N1"):
        m.sfr.write("U1MODE", 0x8002)


def test_a_reset_during_a_transmission_lets_the_byte_on_the_line_finish_before_the_next():
    # The model lets the shift register's byte finish (as for UTXEN = 0; docs/mcu.md "Not
    # modelled"): frames on the wire never overlap, and bytes not yet started are withdrawn.
    m = _uart_mcu()
    wire = Wire("tx", FCY)
    frames, retracted = [], []
    wire.connect(frames.append, retracted.append)
    m.uart1.connect(tx=wire)
    m.run_until(1000)
    for b in b"AB":
        m.sfr.write("U1TXREG", b)
    m.run_until(1100)
    m.software_reset()                       # mid-way through 'A' (1000 .. 1640); 'B' not started
    assert retracted == [1640]
    m.sfr.write("U1BRG", BRG_115200)
    m.sfr.write("U1MODE", 0x8000)
    m.sfr.write("U1STA", 0x0400)
    m.sfr.write("U1TXREG", ord("C"))
    assert [(f.start_cycle, f.byte) for f in frames] == [(1000, ord("A")), (1640, ord("B")), (1640, ord("C"))]


def _received(data, baud, ahead, retract_at=None, resend=b""):
    """Bytes (and FERR bits) UART1 at 115200 reads from `data` sent back to back at `baud`: all
    announced at cycle 0 with send_bytes (`ahead`, as the GPS receiver and the camera do), or each
    frame put on the wire by an event at its own start cycle. With `retract_at = k`, frames k..
    are withdrawn once announced and `resend` goes out from frame k's start instead."""
    m = _uart_mcu()
    wire = Wire("rx", FCY)
    m.uart1.connect(rx=wire)
    step = wire.frame_cycles(baud)
    starts = [int(round(k * step)) for k in range(len(data))]
    if ahead:
        wire.send_bytes(0, data, baud)
        if retract_at is not None:
            wire.retract(starts[retract_at])
            wire.send_bytes(starts[retract_at], resend, baud)
    else:
        for c, b in zip(starts, data):
            m.sched.at(c, lambda c=c, b=b: wire.put(c, b, baud))
    got = []
    for t in range(0, int(len(data) * step) + 2000, 50):   # read faster than frames arrive
        m.run_until(t)
        while m.sfr.U1STA.URXDA:
            ferr = m.sfr.U1STA.FERR                       # FERR belongs to the word at the head
            got.append((m.sfr.read("U1RXREG"), ferr))
    assert m.uart1.rx_overruns == 0
    return got


# 16 bytes of every bit pattern class (a fixed draw, so failures reproduce)
_MIXED = bytes([0x00, 0xFF, 0x55, 0xAA, 0x0F, 0xF0, 0x81, 0x7E, 0x45, 0x46, 0x47, 0x48, 0xC3, 0x3C, 0x01, 0x80])


@pytest.mark.parametrize("mismatch", [0.01, -0.01, 0.03, -0.03, 0.07, -0.07])
def test_a_mismatched_sender_reads_the_same_announced_ahead_or_just_in_time(mismatch):
    # The waveform on the line is the same however early the sender announced it, so the
    # receiver must make the same bytes and framing errors of it: 16 frames announced at once
    # (more than the 4-deep FIFO and its shift register hold) against one frame at a time.
    baud = 115200 * (1 + mismatch)
    ahead = _received(_MIXED, baud, ahead=True)
    assert ahead == _received(_MIXED, baud, ahead=False)
    if abs(mismatch) <= 0.03:                          # inside the +-5 % tolerance: every byte right
        assert ahead == [(b, 0) for b in _MIXED]



def test_frames_withdrawn_from_the_wire_are_not_sampled():
    # 3 % fast sender (decoded bit by bit, not by the matching-baud shortcut): 8 frames announced,
    # frames 3.. withdrawn and replaced (as SerialTransmitter.set_baud does); the receiver reads
    # the replacements at their own start edges, never the withdrawn bytes
    baud = 115200 * 1.03
    got = _received(b"ABCDEFGH", baud, ahead=True, retract_at=3, resend=b"xyzuv")
    assert got == [(b, 0) for b in b"ABCxyzuv"]


def test_frames_withdrawn_and_resent_at_the_receivers_baud_arrive_on_time():
    # the receiver's "still sampling the previous frame" horizon must not stay at a withdrawn
    # frame's: the replacement's first byte completes at its own stop-bit sample
    m = _uart_mcu()
    wire = Wire("rx", FCY)
    m.uart1.connect(rx=wire)
    wire.send_bytes(0, b"ABCDEF", 115200)
    wire.retract(640)
    wire.send(640, ord("x"), 115200)
    m.run_until(640 + 9 * 64 + 9 * 4 - 1)
    assert m.sfr.read("U1RXREG") == ord("A") and m.sfr.U1STA.URXDA == 0
    m.run_until(640 + 9 * 64 + 9 * 4)             # the stop-bit sample of 'x' (as for any byte)
    assert m.sfr.read("U1RXREG") == ord("x")


def _tx_flag_rises(setup, until=4000, ie=True):
    """Cycles at which U1TXIF rises (UTXISEL = 0 unless `setup` says otherwise): as the entries of
    an ISR that clears it at once (ie), and as the trace's FLAG records (without the rise at
    cycle 0 that enabling the transmitter makes, which main clears before `setup`)."""
    from firmware_emu.mcu.trace import read_trace
    import tempfile, os
    rises = []

    def isr():
        rises.append(m.irq["U1TX"].flag_cycle)
        m.irq.clear_flag(m.irq["U1TX"])
        yield 5

    def main():
        s = m.sfr
        s.U1BRG = BRG_115200
        s.U1MODE = 0x8000
        s.U1STA = 0x0400                          # UTXEN (the empty buffer raises U1TXIF), UTXISEL = 0
        m.irq.clear_flag(m.irq["U1TX"])
        if ie:
            s.IPC2.U1TXIP = 1
            s.IEC0.U1TXIE = 1
        yield from setup(m)
        while True:
            yield IDLE
    m = MCU()
    m.load(main, {"U1TX": isr})
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "t.trc")
        m.trace_to(path)
        m.power_on()
        m.run_until(until)
        m.stop_trace()
        flags = [(r.cycle, r.value) for r in read_trace(path) if r.kind == "FLAG" and r.name == "irq.U1TX"]
    ups = [c for c, v in flags if v == 1]
    assert ups[0] == 0 and flags[1] == (0, 0)      # UTXEN's rise, cleared by main
    return rises, ups[1:], m


def test_utxisel_0_interrupts_at_every_hand_over_also_for_bytes_written_in_one_cycle():
    # DS70135 sec 17: UTXISEL = 0, the flag rises each time a word moves from the buffer to the
    # shift register. Three bytes written at cycle 0: 'A' goes straight in (cycle 0), 'B' at 640,
    # 'C' at 1280 (10 x 16 x (BRG + 1) = 640 cycles per frame).
    def setup(m):
        for b in b"ABC":
            m.sfr.U1TXREG = b
        yield 0
    rises, flag_rises, _ = _tx_flag_rises(setup)
    assert rises == [0, 640, 1280] and flag_rises == [0, 640, 1280]


def test_utxisel_0_a_flag_cleared_in_the_cycle_of_a_hand_over_does_not_rise_again_for_it():
    # Polled (U1TXIE = 0). 'A' written at cycle 100 into the idle transmitter goes straight to the
    # shift register: the flag rises at 100; an event later in cycle 100 clears it: it must stay
    # 0 (one hand-over, one rise). Then 'B', 'C' written at 2000: rises at 2000 (B) and is
    # cleared at 2640 (the routine's cost ends in the cycle of C's hand-over, which found the
    # flag still 1): it must stay 0 after that too.
    seen = []

    def setup(m):
        clear = lambda: m.irq.clear_flag(m.irq["U1TX"])
        m.sched.at(100, lambda: (m.sfr.write("U1TXREG", 0x41), m.sched.at(100, clear)))
        yield 2000
        m.sfr.U1TXREG = 0x42
        m.sfr.U1TXREG = 0x43
        yield 640
        clear()                                   # IFS0bits.U1TXIF = 0 at cycle 2640
        yield 1
        seen.append(m.irq["U1TX"].flag)
    _, flag_rises, m = _tx_flag_rises(setup, ie=False)
    assert flag_rises == [100, 2000] and seen == [0]
    assert m.irq["U1TX"].missed == 0


def test_switching_utxisel_moves_the_tx_flag_to_the_new_modes_hand_over():
    # 3 bytes at cycle 0 with UTXISEL = 0 (flag at 0, 640, 1280); at cycle 10 firmware sets
    # UTXISEL = 1: only the hand-over that empties the buffer ('C' at 1280) raises it from then on
    def setup(m):
        for b in b"ABC":
            m.sfr.U1TXREG = b
        yield 10
        m.sfr.U1STA.UTXISEL = 1
    rises, _, _ = _tx_flag_rises(setup)
    assert rises == [0, 1280]
