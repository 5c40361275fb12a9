"""The bench's trace probes (trace/probes.py): UART pins from the wires, withdrawn frames
withdrawn, FIFO depths, main's idle time and busy-waits; none of them changes what the MCU does."""
import pytest

from firmware_emu.mcu import IDLE, MCU, Wire
from firmware_emu.mcu.trace.probes import attach_probes
from firmware_emu.testing import Trace, TraceQueryError


def _uart_mcu(tmp_path, main, probes=True, name="p"):
    m = MCU()
    tx, rx = Wire("tx", m.fcy_hz), Wire("rx", m.fcy_hz)
    m.uart1.connect(tx=tx, rx=rx)
    m.load(main)
    path = tmp_path / f"{name}.trc"
    tr = m.trace_to(str(path))
    if probes:
        attach_probes(m, tr)
    return m, tx, rx, tr, path


def test_a_frame_the_uart_withdraws_leaves_the_pin_and_the_fifo(tmp_path):
    # six bytes written at once at 115200 (640 cycles a frame): one goes to the shift register,
    # four wait in the buffer, the sixth overflows; UTXEN = 0 at cycle 1000 withdraws the four
    # that have not started (the second frame started at 640)
    def main():
        s.U1BRG = 3
        s.U1MODE = 0x8000
        s.U1STA = 0x0400
        for b in b"ABCDEF":
            s.U1TXREG = b
        yield 1000
        s.U1STA = 0x0000
        while True:
            yield IDLE
    m, tx, rx, tr, path = _uart_mcu(tmp_path, lambda: main())
    s = m.sfr
    m.power_on()
    m.run_until(20_000)
    m.stop_trace()
    t = Trace.load(path)
    line = t.line("U1TX")
    assert line.data == b"AB" and list(line.start_cycles) == [0, 640]
    c, depth = t.fifo("UART1", "TX")
    assert list(zip(c.tolist(), depth.tolist())) == [(0, 1), (0, 2), (0, 3), (0, 4), (640, 3), (1000, 0)]
    assert len(t.events("UART1.TXOVF")) == 1 and tr.late_records == 0


def test_the_rx_pin_is_the_sender_s_frames_at_the_sender_s_baud(tmp_path):
    def main():
        s.U1BRG = 3                         # the UART at 115200 ...
        s.U1MODE = 0x8000
        while True:
            yield IDLE
    m, tx, rx, tr, path = _uart_mcu(tmp_path, lambda: main())
    s = m.sfr
    m.power_on()
    rx.send_bytes(100, b"\x55\xaa", 57600)  # ... the sender at 57600: framing errors in the UART
    m.run_until(10_000)
    m.stop_trace()
    t = Trace.load(path)
    line = t.line("U1RX")
    assert line.data == b"\x55\xaa" and set(line.baud.tolist()) == {57600.0}
    assert list(line.start_cycles) == [100, 1380] and list(line.stop_cycles) == [100 + 9 * 128, 1380 + 9 * 128]
    pin = t.pin("U1RX")
    # 0x55 LSB first: start 0, then 1 0 1 0 1 0 1 0, stop 1: a change every bit
    assert list(pin.cycles[:10] - 100) == [128 * k for k in range(10)]
    rx_got = t.received("UART1")
    assert rx_got.framing_errors.any() and rx_got.data != b"\x55\xaa"


def test_main_s_idle_time_and_busy_waits_are_measured(tmp_path):
    # main busy-waits for T1's flag (2000 cycles after TON), then idles; T1's ISR is 40 cycles
    def main():
        s.PR1 = 1999
        s.T1CON = 0x8000
        yield src.flag_set               # while (!IFS0bits.T1IF);
        s.bit.T1IF = 0
        s.IPC0.T1IP = 3
        s.IEC0.T1IE = 1
        while True:
            yield IDLE

    def t1():
        s.bit.T1IF = 0
        yield 40
    m = MCU()
    s, src = m.sfr, m.irq["T1"]
    m.load(main, {"T1": t1})
    path = tmp_path / "w.trc"
    attach_probes(m, m.trace_to(str(path)))
    m.power_on()
    m.run_until(10_001)
    m.stop_trace()
    t = Trace.load(path)
    waits = t.busy_waits("main")
    assert list(waits.labels) == ["main.T1IF"] and list(waits.starts) == [0] and list(waits.ends) == [2000]
    idle = t.main_idle()
    st = m.stats()
    assert idle.total == st.idle_cycles
    assert list(t.irq("T1").entries) == [4004, 6004, 8004, 10_004][:3]
    assert t.end_cycle == 10_001


def test_probes_leave_a_bad_main_refused_as_before_and_attach_once(tmp_path):
    m, tx, rx, tr, path = _uart_mcu(tmp_path, lambda: 42)
    with pytest.raises(TypeError, match="main must be a generator function"):
        m.power_on()
    with pytest.raises(ValueError, match="probes already"):
        attach_probes(m, tr)


def test_a_trace_without_probes_has_no_rx_pins_and_says_why(tmp_path):
    def main():
        while True:
            yield IDLE
    m, tx, rx, tr, path = _uart_mcu(tmp_path, lambda: main(), probes=False, name="bare")
    m.power_on()
    m.run_until(1000)
    m.stop_trace()
    t = Trace.load(path)
    with pytest.raises(TraceQueryError, match="RX pins are recorded by the bench's probes"):
        t.line("U1RX")
    with pytest.raises(TraceQueryError, match="no IDLE records"):
        t.main_idle()
