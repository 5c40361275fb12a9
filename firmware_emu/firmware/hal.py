"""The firmware's hardware layer: what the C gets from <p30f4011.h> and the peripheral library's
macros, bound once per MCU so that every part of the firmware reaches the hardware the same way.

    hal = Hal(mcu)
    hal.clear_flag(hal.source("T1"))      # IFS0bits.T1IF = 0
    hal.set_enable(src, 1)                # IEC0bits.U1TXIE = 1
    hal.set_priority("U2RX", 2)           # IPC6bits.U2RXIP = 2
    saved = hal.cpu.ipl; hal.set_ipl(3)   # SET_AND_SAVE_CPU_IPL(saved, 3)
    rx = hal.uart_rx(2)                   # U2STAbits.URXDA, U2STAbits.OERR, U2RXREG

The accessors are the MCU's own bound methods and the SFR file's bound readers and writers
(`sfr.reader`, `sfr.writer`, `sfr.field_reader`), made once here and shared (a part asking for
the same field twice gets the same function), so the ISRs' hot paths cost no lookup.
"""
from __future__ import annotations

from typing import Callable, NamedTuple


class UartRx(NamedTuple):
    """The receive side of UARTn, as its ISR reads it."""
    data_available: Callable[[], int]   # UxSTAbits.URXDA
    overrun: Callable[[], int]          # UxSTAbits.OERR
    read_byte: Callable[[], int]        # UxRXREG
    clear_overrun: Callable[[], None]   # UxSTAbits.OERR = 0 (restarts reception, DS70135 sec 17)


class Hal:
    def __init__(self, mcu):
        sfr, irq, cpu = mcu.sfr, mcu.irq, mcu.cpu
        self.sfr = sfr
        self.irq = irq
        self.cpu = cpu                      # cpu.ipl reads SR<7:5>
        #: the SFR file's values: plain registers (ADCBUFn, LATx) read as the C reads a variable
        self.values = sfr.values
        self.read = sfr.read
        self.write = sfr.write
        self.set_field = sfr.set_field
        # interrupt controller and CPU (DS70135 sec 5)
        self.clear_flag = irq.clear_flag    # IFSxbits.xxIF = 0
        self.raise_flag = irq.raise_flag    # IFSxbits.xxIF = 1: a software interrupt request
        self.set_enable = irq.set_enable    # IECxbits.xxIE = v
        self.set_ipl = cpu.set_ipl          # SR<7:5> = ipl
        self.disi = cpu.disi                # DISI #n
        self._readers: dict = {}

    def source(self, name: str):
        """The interrupt source `name` ("T1", "U2RX", ...): its flag, enable and priority."""
        return self.irq[name]

    def set_priority(self, name: str, level: int) -> None:
        """IPCnbits.xxIP = level (the ADC's field is ADIP)."""
        src = self.irq[name]
        prefix = "AD" if name == "ADC" else name
        self.set_field(f"IPC{src.irq // 4}", f"{prefix}IP", level)

    # -- bound accessors, made once -------------------------------------------------------------
    def reader(self, reg: str) -> Callable[[], int]:
        return self._cached(("r", reg), lambda: self.sfr.reader(reg))

    def writer(self, reg: str) -> Callable[[int], None]:
        return self._cached(("w", reg), lambda: self.sfr.writer(reg))

    def field_reader(self, reg: str, field: str) -> Callable[[], int]:
        return self._cached(("f", reg, field), lambda: self.sfr.field_reader(reg, field))

    def uart_rx(self, n: int) -> UartRx:
        sta = f"U{n}STA"
        set_field = self.set_field
        return self._cached(("uart_rx", n), lambda: UartRx(
            self.field_reader(sta, "URXDA"), self.field_reader(sta, "OERR"),
            self.reader(f"U{n}RXREG"), lambda: set_field(sta, "OERR", 0)))

    def _cached(self, key, make):
        fn = self._readers.get(key)
        if fn is None:
            fn = self._readers[key] = make()
        return fn
