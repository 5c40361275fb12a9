"""main(): what the C does from the reset vector on (thesis fig 4.1): crt0's RAM
initialisation, the reset cause from RCON, every peripheral configured through its registers,
the compass's start-up RAM write, the priorities of table 4.2, the interrupts enabled, the
three timers started, then the main loop.

The timers are started last, T1 at the very end: `GondolaFirmware.configured_cycle` is the cycle
of that T1CON write, and the first IMU packet follows one T1 period (20 ms) after it.

The main loop only drives the LEDs (the GPS-fix LED of fig 4.1, and a status LED that blinks
at 1 Hz while the motors are commanded and stays lit while the command watchdog holds them
stopped) and clears the watchdog timer; between two interrupts it has nothing to do
(`yield IDLE`).
"""
from .. import board
from ..mcu import IDLE
from . import costs as C
from .priorities import PRIORITIES
from .telemetry import PR1_20MS, T1CON_RUN

# RCON bits (DS70135 sec 20) -> protocol.link.RESET_CAUSES, most specific first.
RCON_CAUSES = ((1 << 15, "trap"), (1 << 14, "illegal_opcode"), (1 << 4, "watchdog"),
               (1 << 6, "software"), (1 << 7, "mclr"), (1 << 0, "power_on"), (1 << 1, "brown_out"))
RCON_CAUSE_MASK = sum(bit for bit, _ in RCON_CAUSES)

U1MODE_RUN = 0x8000 | (board.UART1_ALTIO << 10)   # UARTEN, ALTIO (I2C owns RF2/RF3), 8N1
U1STA_RUN = 0x8400          # UTXISEL = 1 (flag when the TX buffer empties), UTXEN; URXISEL = 00
U2MODE_RUN = 0x8000         # UARTEN, 8N1; the receiver is pre-configured, nothing is sent to it
U2STA_RUN = 0x0000          # URXISEL = 00: a flag per received byte
PR2_5MS, T2CON_RUN = 4607, 0x8010      # 1:8: (4607 + 1) x 8 = 5 ms
PR3_1S, T3CON_RUN = 28799, 0x8030      # 1:256: (28799 + 1) x 256 = 1 s
STATUS_BLINK_TICKS = 25                 # 0.5 s on, 0.5 s off


def reset_cause(rcon: int) -> str:
    for bit, name in RCON_CAUSES:
        if rcon & bit:
            return name
    return "unknown"


def uart_brg(fcy_hz: int, baud: int) -> int:
    """UxBRG = Fcy / (16 baud) - 1 (DS70135 sec 17), rounded to the nearest."""
    return round(fcy_hz / (16 * baud)) - 1


def main_routine(fw):
    """The main loop as a generator function bound to `fw` (restarted at every reset)."""
    mcu = fw.mcu
    hal = fw.hal
    s = hal.sfr

    def main():
        fw.init_ram()                         # crt0: .bss cleared, .data copied
        yield C.CRT0
        rcon = s.read("RCON")
        fw.rcon_at_boot = rcon
        fw.reset_cause = reset_cause(rcon)
        s.write("RCON", rcon & ~RCON_CAUSE_MASK)   # so the next reset's cause stands alone
        fw.boot_count += 1
        yield C.RESET_CAUSE_DECODE
        extra = fw.extra_cycles.get("main")

        # GPIO: relays and LEDs are outputs, all off (relay off = forward)
        for pin in board.GPIO_OUTPUTS:
            port, bit = pin[1], int(pin[2:])
            s.write(f"LAT{port}", s.read(f"LAT{port}") & ~(1 << bit))
            s.write(f"TRIS{port}", s.read(f"TRIS{port}") & ~(1 << bit))
        yield 2 * len(board.GPIO_OUTPUTS) * C.SFR_WRITE

        # UART1: the radio; UART2: the GPS receiver
        s.write("U1BRG", uart_brg(mcu.fcy_hz, board.RADIO_BAUD))
        s.write("U1MODE", U1MODE_RUN)
        s.write("U1STA", U1STA_RUN)
        s.write("U2BRG", uart_brg(mcu.fcy_hz, board.GPS_BAUD))
        s.write("U2MODE", U2MODE_RUN)
        s.write("U2STA", U2STA_RUN)
        yield C.PERIPHERAL_INIT_CALL + 6 * C.SFR_WRITE

        yield from fw.analog.configure()
        yield from fw.motors.configure()
        yield from fw.anemometer.configure()
        yield from fw.compass.configure()
        yield C.PERIPHERAL_INIT_CALL * 4
        yield from fw.compass.startup_ram_write()

        # timers' periods (started below, after the interrupts)
        s.write("PR1", PR1_20MS)
        s.write("PR2", PR2_5MS)
        s.write("TMR2", (PR2_5MS + 1) // 2)   # T2 matches half-way between T1's (analog.py)
        s.write("PR3", PR3_1S)
        yield 4 * C.SFR_WRITE

        # priorities (table 4.2), flags cleared, interrupts enabled
        for name, level in PRIORITIES.items():
            hal.set_priority(name, level)
        yield len(PRIORITIES) * C.SFR_WRITE
        for name in PRIORITIES:
            if name != "U1TX":                # U1TXIF stays: it means "TX buffer empty"
                hal.clear_flag(hal.source(name))
        yield 3
        for name in PRIORITIES:
            if name != "U1TX":                # U1TX is enabled by whoever queues a packet
                hal.set_enable(hal.source(name), 1)
        yield 3 * C.SFR_WRITE

        # start the timers, T1 last
        s.write("T3CON", T3CON_RUN)
        yield C.SFR_WRITE
        s.write("T2CON", T2CON_RUN)
        yield C.SFR_WRITE
        s.write("T1CON", T1CON_RUN)
        fw.configured_cycle = mcu.now
        yield C.SFR_WRITE

        # The loop passes once after every interrupt (~1700 times per virtual second), so what
        # it reads is bound once here (the parts are the same objects across resets).
        fix_reg, fix_bit = fw.led_bits[board.LED_GPS_FIX]
        status_reg, status_bit = fw.led_bits[board.LED_STATUS]
        gps, motors, telemetry = fw.gps, fw.motors, fw.telemetry
        latch = s.values                      # LATx, read as the C's LATDbits do
        clrwdt = mcu.resets.rearm_wdt         # mcu.clrwdt(), without its call
        while True:
            # the LEDs: a LATx write only when the bit changes
            v = latch[fix_reg]
            new = (v | fix_bit) if gps.fix_ok else (v & ~fix_bit)
            if new != v:
                s.write(fix_reg, new)
            on = motors.timed_out or (telemetry.tick // STATUS_BLINK_TICKS) & 1 == 0
            v = latch[status_reg]
            new = (v | status_bit) if on else (v & ~status_bit)
            if new != v:
                s.write(status_reg, new)
            clrwdt()                          # CLRWDT: main still runs (if the WDT fuse is on)
            yield C.MAIN_LOOP_PASS
            if extra:
                yield extra
            yield IDLE

    return main

