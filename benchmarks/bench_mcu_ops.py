"""What one operation of the MCU model costs, in microseconds of CPU time (best of 5 runs).

The figures a firmware or device author can multiply by their own rates to estimate a real-time
factor (docs/mcu.md, Performance). Each is measured on a minimal MCU doing only that operation:
  isr            a Timer1 match taken by an ISR that clears its flag and yields 10, back to an
                 idle main (2 events: the match and the entry; one generator per entry)
  adc conversion an auto-sample, auto-convert scan with no interrupt (1 event each)
  tx byte, busy  main writing bytes behind `yield uart1.tx_not_full` at 115200 (no event while
                 nothing else is scheduled)
  rx byte        a byte sent on a wire into UART2's FIFO (Wire.send + 1 event; U2RXIF raised, its
                 interrupt disabled) and read from U2RXREG
  bit write      `sfr.bit.T1IF = 0` with the flag already clear (the access path alone)
  register write `sfr.ADPCFG = v` and field write `sfr.ADPCFG.PCFG3 = 1` (read-modify-write) on a
                 register no peripheral owns (the path alone; an owner's hook adds its own work)
  register read  `sfr.read("U2STA")` (UART status computed at the current cycle)
Usage: python benchmarks/bench_mcu_ops.py
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from firmware_emu.mcu import IDLE, MCU, Wire  # noqa: E402


def best_of(fn, repeat=5):
    best = None
    for _ in range(repeat):
        t0 = time.process_time()
        n = fn()
        dt = (time.process_time() - t0) / n
        best = dt if best is None else min(best, dt)
    return best * 1e6


def isr():
    m = MCU()
    s = m.sfr

    def main():
        s.PR1 = 999
        s.T1CON = 0x8000
        s.IEC0 = 1 << 3
        while True:
            yield IDLE

    def t1():
        s.bit.T1IF = 0
        yield 10
    m.load(main, {"T1": t1})
    m.power_on()
    m.run_until(1000 * 20_000)
    return 20_000


def adc_conversion():
    m = MCU()
    s = m.sfr
    for ch in range(5):
        m.adc.attach(ch, lambda t, v=0.5 * ch: v)

    def main():
        s.ADCON3 = 0x0F3F
        s.ADCSSL = 0x1F
        s.ADCON2 = (1 << 10) | (4 << 2)
        s.ADCON1 = 0x80E4
        while True:
            yield IDLE
    m.load(main)
    m.power_on()
    m.run_for(2.0)
    return m.adc.conversions


def tx_byte_busy():
    m = MCU()
    wire = Wire("tx", m.fcy_hz)
    wire.connect(lambda f: None)
    m.uart1.connect(tx=wire)
    u1 = m.uart1

    def main():
        m.sfr.U1BRG = 3
        m.sfr.U1MODE = 0x8000
        m.sfr.U1STA = 0x0400
        while True:
            yield u1.tx_not_full
            u1.write_byte(0x55)
            yield 6
    m.load(main)
    m.power_on()
    m.run_for(1.0)
    return wire.frames_sent


def rx_byte():
    m = MCU()
    wire = Wire("rx", m.fcy_hz)
    m.uart2.connect(rx=wire)
    m.sfr.U2BRG = 7
    m.sfr.U2MODE = 0x8000
    rd = m.sfr.read
    t = 0
    n = 0
    for k in range(1000):                      # 4 bytes into the FIFO, then read them out
        t = wire.send_bytes(t, b"\x01\x02\x03\x04", 57600)
        m.run_until(t)
        for _ in range(4):
            rd("U2RXREG")
        n += 4
    return n


def sfr_ops():
    m = MCU()
    s = m.sfr
    bit = s.bit
    n = 100_000
    out = {}

    def bits():
        for _ in range(n):
            bit.T1IF = 0
        return n

    def reg():
        for i in range(n):
            s.ADPCFG = 0x10
        return n

    def field():
        adpcfg = s.ADPCFG
        for i in range(n):
            adpcfg.PCFG3 = 1
        return n

    def read():
        rd = s.read
        for _ in range(n):
            rd("U2STA")
        return n
    for name, fn in (("bit write", bits), ("register write", reg), ("field write", field), ("register read", read)):
        out[name] = best_of(fn)
    return out


def main(argv=None):
    argparse.ArgumentParser(prog="benchmarks/bench_mcu_ops.py",
                            description="CPU time of one MCU-model operation (takes no arguments).").parse_args(argv)
    print("MCU model, CPU time per operation (best of 5; shared machine: +-10 %)")
    for name, fn in (("isr", isr), ("adc conversion", adc_conversion), ("tx byte, busy", tx_byte_busy),
                     ("rx byte", rx_byte)):
        print(f"  {name:16} {best_of(fn):6.2f} us")
    for name, us in sfr_ops().items():
        print(f"  {name:16} {us:6.2f} us   (including the loop that calls it)")


if __name__ == "__main__":
    main()
