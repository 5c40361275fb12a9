"""U1RX: the ground station's commands, received byte by byte as they arrive (thesis 4.1.2, 4.1.7).

Each received byte raises U1RXIF (URXISEL = 00); the ISR reads every byte the FIFO holds and
runs each, one at a time, through the firmware's own command receiver (command_receiver.py: a
C-like state machine, sync on 0xA5, SIG1 selects the length, the running Fletcher-8, the stop
byte, the field ranges). Only a whole, checked packet is acted on; everything the receiver
rejects (unknown signature, checksum, stop byte, a field out of range such as a wrong magic)
is counted in `cmd_bad` and never applied.

  MOTORS         duty and relay direction of both ESCs (motors.py), resets the command watchdog
  RESET_PIC      the RESET instruction (`yield RESET`): RCON.SWR, main restarts, RAM is re-initialised
  RESET_COMPASS  the compass's re-initialisation sequence from the next T1 tick (compass.py)
  HEARTBEAT      keeps the ground station's time and counter; no other effect

A receive overrun (OERR, the ISR was held off for more than 5 byte times) is counted once;
the bytes still in the FIFO are read first, then OERR is cleared (which restarts reception).
"""
from typing import Any, NamedTuple

from protocol.link import UPLINK

from ..mcu import RESET
from . import costs as C
from .command_receiver import CommandReceiver
from .isr import isr
from .packing import payload_unpacker


class AcceptedCommand(NamedTuple):
    """What the bench's listeners get of each accepted packet (not the C's: it has no copy)."""
    name: str
    signature: int
    fields: Any                 # the payload's fields by name (a named tuple)
    raw: bytes                  # SIG0 .. STOP


class Uplink:
    def __init__(self, fw):
        self.fw = fw
        # The bench's instruments, not the firmware's RAM (a reset keeps them): each gets every
        # packet the receiver accepted, before it is acted on (tests/e2e audits them).
        self.listeners = []
        self.rx = fw.hal.uart_rx(1)
        # the dispatch, from the uplink table: per SIG1, the payload's fields by name (the C's
        # struct of that command) and the handler `on_<name>` (a generator of the handling's
        # cycles); a packet type without a handler is an error here
        self._dispatch_by_signature = {}
        for t in UPLINK.types:
            handler = getattr(self, f"on_{t.name.lower()}", None)
            if handler is None:
                raise TypeError(f"Uplink: no handler on_{t.name.lower()} for the uplink's {t.name} packet")
            self._dispatch_by_signature[t.signature] = (t.name, payload_unpacker(t.layout), handler)
        self.receiver = CommandReceiver()
        self.init_ram()

    def init_ram(self):
        self.receiver.reset()
        self.good = 0
        self.overruns = 0
        self.by_name = {t.name: 0 for t in UPLINK.types}
        self.last_heartbeat = None      # (gs_time_ms, seq)

    @property
    def bad(self):
        return self.receiver.bad

    @isr("U1RX", prologue=C.ISR_PROLOGUE)
    def u1rx_isr(self):
        receiver = self.receiver
        step = receiver.byte
        rx = self.rx
        urxda, rxreg = rx.data_available, rx.read_byte
        while urxda():                   # while (U1STAbits.URXDA)
            yield step(rxreg() & 0xFF) + C.UART_RX_LOOP
            if receiver.ready:
                receiver.ready = False
                yield from self._dispatch(receiver)
        if rx.overrun():
            self.overruns += 1
            self.fw.note_overrun()
            rx.clear_overrun()
            yield C.UART_OERR_HANDLE
        yield C.UART_OERR_CHECK + C.ISR_EPILOGUE

    def _dispatch(self, receiver):
        name, unpack, handler = self._dispatch_by_signature[receiver.command.signature]
        fields = unpack(receiver.buf)
        if self.listeners:
            packet = AcceptedCommand(name, receiver.command.signature, fields, receiver.packet_bytes())
            for listener in self.listeners:
                listener(packet)
        self.good += 1
        self.by_name[name] += 1
        yield C.LINK_PACKET_DISPATCH            # switch (SIG1), the good-packet counter
        yield from handler(fields)

    # -- the handlers, one per uplink packet type (protocol.link.UPLINK) ----------------------------
    def on_motors(self, f):
        yield from self.fw.motors.apply(f.motor1_permille, f.motor2_permille)

    def on_reset_pic(self, f):
        yield RESET

    def on_reset_compass(self, f):
        self.fw.compass.request_reset()
        yield C.COMPASS_RESET_REQUEST

    def on_heartbeat(self, f):
        self.last_heartbeat = (f.gs_time_ms, f.seq)
        yield C.HEARTBEAT_STORE
