"""U1RX: the ground station's commands, parsed byte by byte as they arrive (thesis 4.1.2, 4.1.7).

Each received byte raises U1RXIF (URXISEL = 00); the ISR reads every byte the FIFO holds and
feeds it, one at a time, to protocol's ground-link parser (`LinkParser("up")`), which is what
the C's byte-wise state machine does: sync on 0xA5, SIG1 selects the length, then the
Fletcher-8 and the stop byte. Only a whole, checked packet is acted on; everything the parser
rejects (checksum, stop byte, unknown signature, a field out of range such as a wrong magic)
is counted in `cmd_bad` and never applied.

  MOTORS         duty and relay direction of both ESCs (motors.py), resets the command watchdog
  RESET_PIC      the RESET instruction (`yield RESET`): RCON.SWR, main restarts, RAM is re-initialised
  RESET_COMPASS  the compass's re-initialisation sequence from the next T1 tick (compass.py)
  HEARTBEAT      keeps the ground station's time and counter; no other effect

A receive overrun (OERR, the ISR was held off for more than 5 byte times) is counted once;
the bytes still in the FIFO are read first, then OERR is cleared (which restarts reception).
"""
from protocol.link import UPLINK, LinkParser

from ..mcu import RESET
from . import costs as C
from .isr import isr

ONE_BYTE = [bytes((b,)) for b in range(256)]
BAD_COUNTERS = ("checksum_errors", "length_errors", "stop_errors", "field_errors")


class Uplink:
    def __init__(self, fw):
        self.fw = fw
        # The bench's instruments, not the firmware's RAM (a reset keeps them): each gets every
        # packet the parser accepted, before it is acted on (tests/e2e audits them).
        self.listeners = []
        self.rx = fw.hal.uart_rx(1)
        # the dispatch, from the uplink table: each packet type's handler is the method
        # `on_<name>` (a generator of the handling's cycles); a type without one is an error here
        self._handlers = {}
        for t in UPLINK.types:
            handler = getattr(self, f"on_{t.name.lower()}", None)
            if handler is None:
                raise TypeError(f"Uplink: no handler on_{t.name.lower()} for the uplink's {t.name} packet")
            self._handlers[t.name] = handler
        self.init_ram()

    def init_ram(self):
        self.parser = LinkParser("up")
        self.good = 0
        self.overruns = 0
        self.by_name = {t.name: 0 for t in UPLINK.types}
        self.last_heartbeat = None      # (gs_time_ms, seq)

    @property
    def bad(self):
        c = self.parser.stats
        return sum(c[k] for k in BAD_COUNTERS)

    @isr("U1RX", prologue=C.ISR_PROLOGUE)
    def u1rx_isr(self):
        feed = self.parser.feed
        rx = self.rx
        urxda, rxreg = rx.data_available, rx.read_byte
        while urxda():                   # while (U1STAbits.URXDA)
            packets = feed(ONE_BYTE[rxreg() & 0xFF])
            yield C.PARSER_PER_BYTE + C.UART_RX_LOOP
            for p in packets:
                yield from self._dispatch(p)
        if rx.overrun():
            self.overruns += 1
            self.fw.note_overrun()
            rx.clear_overrun()
            yield C.UART_OERR_HANDLE
        yield C.UART_OERR_CHECK + C.ISR_EPILOGUE

    def _dispatch(self, packet):
        name = packet.name
        for listener in self.listeners:
            listener(packet)
        self.good += 1
        self.by_name[name] += 1
        yield C.LINK_PACKET_DISPATCH            # switch (SIG1), the good-packet counter
        yield from self._handlers[name](packet.fields)

    # -- the handlers, one per uplink packet type (protocol.link.UPLINK) ----------------------------
    def on_motors(self, f):
        yield from self.fw.motors.apply(f["motor1_permille"], f["motor2_permille"])

    def on_reset_pic(self, f):
        yield RESET

    def on_reset_compass(self, f):
        self.fw.compass.request_reset()
        yield C.COMPASS_RESET_REQUEST

    def on_heartbeat(self, f):
        self.last_heartbeat = (f["gs_time_ms"], f["seq"])
        yield C.HEARTBEAT_STORE
