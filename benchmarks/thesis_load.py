"""A synthetic gondola firmware with the thesis's interrupt load (issue 3, "Measure"), shared by
benchmarks/bench_mcu.py and tests that check it stays correct.

T1 50 Hz: 37-byte telemetry packet to UART1 at 115200; T2 200 Hz: starts a
5-channel ADC scan; ADC 200 Hz: reads the 5 results; T3 1 Hz (PR3 28799 at 1:256: the thesis's
1 s timeout, its ISR counts seconds); IC1 about 2 Hz anemometer edges captured on the same,
free-running Timer3 (the ISR takes each pulse period as the difference of two captures modulo
PR3 + 1 ticks, so it never writes TMR3 and T3 keeps its 1 s match); UART2 at 57600 carrying 4 Hz
GPS bursts of 140 bytes (560 bytes/s), each byte
raising U2RX; PWM 50 Hz updating two duty cycles. Priorities: the thesis's table 4.2 order mapped
onto 7 levels (REFERENCE.md sec 2). Cycle costs are plausible guesses for compiled C.

Two ways to send the packet (`tx=`):
- "busy" (the thesis's code): the T1 ISR writes the 37 bytes itself, busy-waiting on UTXBF for
  3.2 ms at priority 3, which overruns UART2's 4-deep RX FIFO (U2RX is below T1).
- "interrupt" (what a firmware that must not overrun UART2 does): the T1 ISR copies the packet
  into a RAM ring buffer and enables U1TX; the U1TX ISR (UTXISEL = 1: flag when the TX buffer
  empties; priority 1, just below U2RX) refills up to 4 bytes per interrupt and disables its
  interrupt when the ring is empty.
"""
from collections import deque

from firmware_emu.mcu import IDLE, MCU, Wire

PRIORITIES = {"IC1": 7, "PWM": 7, "ADC": 6, "T3": 5, "T2": 4, "T1": 3, "U2RX": 2, "U1RX": 1, "U1TX": 1}
TX_VARIANTS = ("busy", "interrupt")
TX_REFILL_BYTES = 4   # U1TX ISR: bytes written per interrupt (the 4-deep TX FIFO)
GPS_BURST_BYTES = 140
GPS_RATE_HZ = 4
T3_PERIOD_TICKS = 28800   # PR3 + 1: TMR3 counts 0..28799 at 1:256, 1 s


def build(seed=1, tx="busy"):
    if tx not in TX_VARIANTS:
        raise ValueError(f"thesis_load.build: tx must be one of {TX_VARIANTS}, got {tx!r}")
    mcu = MCU()
    s = mcu.sfr
    bit = s.bit
    u1, u2, adc, ic1 = mcu.uart1, mcu.uart2, mcu.adc, mcu.ic1
    radio = Wire("radio-down", mcu.fcy_hz)
    gps = Wire("gps", mcu.fcy_hz)
    u1.connect(tx=radio)
    u2.connect(rx=gps)
    for ch, v in enumerate((2.5, 2.6, 2.4, 1.25, 2.52)):
        adc.attach(ch, lambda t, v=v: v + 0.01 * ((int(t * 1000) % 7) - 3))
    acc = {"adc": 0, "gps": 0, "ic": 0, "ic_periods": [], "t3": 0, "pwm": 0}
    last_capture = [None]
    packet = bytes(range(37))

    def main():
        s.PR1 = 2303; s.T1CON = 0x8020              # 20 ms: 1:64
        s.PR2 = 4607; s.T2CON = 0x8010              # 5 ms: 1:8
        s.PR3 = T3_PERIOD_TICKS - 1; s.T3CON = 0x8030  # 1 s: 1:256
        s.U1BRG = 3; s.U1MODE = 0x8000                # 115200
        s.U1STA = 0x8400 if tx == "interrupt" else 0x0400   # UTXEN (+ UTXISEL = 1)
        s.U2BRG = 7; s.U2MODE = 0x8000                 # 57600
        s.ADCON3 = 0x0F3F                              # SAMC 15 TAD, ADCS 63 -> TAD 32 Tcy
        s.ADCHS = 0; s.ADCSSL = 0x001F
        s.ADCON2 = (1 << 10) | (4 << 2)                # CSCNA, SMPI = 4: interrupt after 5
        s.ADCON1 = 0x80E0                              # ADON, SSRC = 111 (auto-convert), ASAM = 0
        s.IC1CON = 0x0003                              # every rising edge, TMR3
        s.PTPER = 2303; s.PDC1 = 230; s.PDC2 = 230
        s.PTCON = 0x800C                               # PTEN, 1:64
        for name, p in PRIORITIES.items():
            s.set_field(f"IPC{mcu.irq[name].irq // 4}", ("AD" if name == "ADC" else name) + "IP", p)
        s.IEC0 = (1 << 1) | (1 << 3) | (1 << 6) | (1 << 7) | (1 << 11)
        s.IEC1 = 1 << 8
        s.IEC2 = 1 << 7
        yield 200
        while True:
            yield IDLE

    def t1():
        bit.T1IF = 0
        yield 12
        for b in packet:
            yield u1.tx_not_full
            u1.write_byte(b)
            yield 6
        yield 8

    ring = deque()

    def t1_ring():
        bit.T1IF = 0
        yield 12
        ring.extend(packet)                            # memcpy into the ring buffer
        yield 4 * len(packet)
        s.IEC0.U1TXIE = 1                              # the U1TX ISR drains it
        yield 8

    def u1tx():
        bit.U1TXIF = 0
        yield 10
        n = 0
        while ring and n < TX_REFILL_BYTES:
            s.U1TXREG = ring.popleft()
            yield 7
            n += 1
        # the first byte into an idle transmitter goes straight to the shift register, which
        # empties the buffer and sets U1TXIF at once: clear it again, or the ISR would re-enter
        # now and overfill the FIFO
        bit.U1TXIF = 0
        if not ring:
            s.IEC0.U1TXIE = 0                          # nothing left: stop interrupting
        yield 4

    def t2():
        bit.T2IF = 0
        adc_con = s.ADCON1
        adc_con.ASAM = 1                                # start sampling: the scan runs by itself
        yield 14

    def adc_isr():
        bit.ADIF = 0
        s.ADCON1.ASAM = 0
        total = 0
        for i in range(5):
            total += s.read(f"ADCBUF{i}")
            yield 3
        acc["adc"] += total
        yield 30

    def u2rx():
        bit.U2RXIF = 0
        if s.read("U2STA") & 2:                        # OERR: clear it (empties the FIFO)
            s.U2STA.OERR = 0
            yield 4
        while s.read("U2STA") & 1:
            acc["gps"] = (acc["gps"] + u2.read_byte()) & 0xFFFF
            yield 22

    def ic1_isr():
        bit.IC1IF = 0
        cap = ic1.read()
        acc["ic"] += cap
        if last_capture[0] is not None:            # TMR3 ticks (256 Tcy) since the previous edge
            acc["ic_periods"].append((cap - last_capture[0]) % T3_PERIOD_TICKS)
        last_capture[0] = cap
        yield 40

    def t3():
        bit.T3IF = 0
        acc["t3"] += 1
        yield 25

    def pwm_isr():
        bit.PWMIF = 0
        acc["pwm"] += 1
        d = 230 + (acc["pwm"] % 50)
        s.PDC1 = d
        s.PDC2 = 460 - d
        yield 20

    isrs = {"T1": t1, "T2": t2, "ADC": adc_isr, "U2RX": u2rx, "IC1": ic1_isr, "T3": t3, "PWM": pwm_isr}
    if tx == "interrupt":
        isrs["T1"] = t1_ring
        isrs["U1TX"] = u1tx
    mcu.load(main, isrs)

    fcy = mcu.fcy_hz

    def gps_bursts():
        # a burst every 250 ms, starting 3 ms in: one pending event at a time
        k = 0
        while True:
            yield int(0.003 * fcy + k * fcy / GPS_RATE_HZ), k
            k += 1

    it = gps_bursts()

    def send_burst():
        t, k = next(it)
        gps.send_bytes(t, bytes((k + i) & 0xFF for i in range(GPS_BURST_BYTES)), 57600)
        mcu.sched.at(next_t[0], send_burst)
        next_t[0] = int(0.003 * fcy + (k + 2) * fcy / GPS_RATE_HZ)
    next_t = [int(0.003 * fcy + fcy / GPS_RATE_HZ)]
    mcu.sched.at(0, send_burst)

    def anemometer():
        # ~2 Hz pulses with a deterministic wobble (period 0.45..0.55 s), 1 ms high
        t = 0.1
        k = 0
        while True:
            period = 0.5 + 0.05 * (((k * 7919 + seed) % 11) - 5) / 5
            yield round(t * fcy), 1
            yield round((t + 0.001) * fcy), 0
            t += period
            k += 1

    ic1.attach(anemometer())
    return mcu, acc, radio
