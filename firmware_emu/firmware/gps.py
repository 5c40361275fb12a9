"""U2RX: the GPS receiver's UBX stream, parsed byte by byte (thesis 4.1.8), and the GPS packet
forwarded to the ground station once per receiver epoch.

The fix ages out (issue 11, rig adds): NAV-SOL stores the T1 tick it came at, and T1 clears
`fix_ok` when none has come for `gps_fix_max_age_ms` (1.5 s) (telemetry.py), so an outage or a
line gone bad does not keep the last fix for ever as the thesis's firmware would.

Each byte raises U2RXIF; the ISR runs every byte in the FIFO, one at a time, through the
firmware's own UBX receiver (ubx_receiver.py: a C-like state machine with its running
Fletcher-8 and a 64-byte buffer). Of each checked frame the firmware keeps:
  NAV-POSLLH  iTOW, lat, lon, hMSL, hAcc
  NAV-VELNED  iTOW, velN, velE, velD (cm/s, saturated to 16 bits in the packet)
  NAV-SOL     iTOW, gpsFix, flags.gpsfixOK, numSV
When all three carry the same iTOW (the receiver's epoch is complete, whatever order it sends
them in), the GPS packet is built and queued on the downlink ring inside a critical section
(IPL raised to T1's level 3, the other producer). Each epoch is sent once. The fix (gpsfixOK
and a 2D/3D or GPS + dead-reckoning fix) drives the IMU status bit and the main loop's LED.
"""
from protocol.link import GPS as GPS_PACKET
from protocol.ubx_messages import BY_NAME as UBX

from . import costs as C
from .framing import frame_packet
from .isr import isr
from .packing import payload_packer, payload_unpacker
from .priorities import PRIORITIES
from .ubx_receiver import UbxReceiver

FIX_TYPES_WITH_POSITION = (2, 3, 4)   # 2D, 3D, GPS + dead reckoning (NAV-SOL gpsFix)
I2_MAX = 0x7FFF
_PACK = payload_packer(GPS_PACKET.layout)
# the fields kept of each NAV message (C: the struct members copied out of the receive buffer)
_POSLLH = payload_unpacker(UBX["NAV-POSLLH"].layout, "iTOW", "lat", "lon", "hMSL", "hAcc")
_VELNED = payload_unpacker(UBX["NAV-VELNED"].layout, "iTOW", "velN", "velE", "velD")
_SOL = payload_unpacker(UBX["NAV-SOL"].layout, "iTOW", "gpsFix", "flags", "numSV")
POSLLH, VELNED, SOL = 1, 2, 3
#: (class, id, payload length) -> which NAV message: the frame's identity, as UBX_CK_B tests it
NAV_KEYS = {(m.msg_class, m.msg_id, m.layout.size): kind for m, kind in (
    (UBX["NAV-POSLLH"], POSLLH), (UBX["NAV-VELNED"], VELNED), (UBX["NAV-SOL"], SOL))}


def _sat16(v):
    return I2_MAX if v > I2_MAX else (-I2_MAX - 1 if v < -I2_MAX - 1 else v)


class GpsForwarder:
    def __init__(self, fw):
        self.fw = fw
        self.hal = fw.hal
        self.rx = fw.hal.uart_rx(2)
        self.critical_ipl = PRIORITIES["T1"]
        self.receiver = UbxReceiver()
        self.init_ram()

    def init_ram(self):
        self.receiver.reset()
        self.posllh = None
        self.velned = None
        self.sol = None
        self.last_sent_itow = None
        self.fix_ok = False
        self.sol_tick = 0               # the T1 tick of the latest NAV-SOL (the fix's age)
        self.fixes_aged_out = 0
        self.epochs_sent = 0
        self.epochs_dropped = 0
        self.nav_frames_kept = 0        # instrumentation: NAV frames whose fields were stored
        self.overruns = 0

    @property
    def good(self):
        return self.receiver.frames

    @property
    def bad(self):
        r = self.receiver
        return r.checksum_errors + r.length_errors

    @isr("U2RX", prologue=C.ISR_PROLOGUE)
    def u2rx_isr(self):
        receiver = self.receiver
        step = receiver.byte
        rx = self.rx
        urxda, rxreg = rx.data_available, rx.read_byte
        while urxda():                   # while (U2STAbits.URXDA)
            yield step(rxreg() & 0xFF) + C.UART_RX_LOOP
            if receiver.ready:
                receiver.ready = False
                yield from self._frame(receiver)
        if rx.overrun():
            self.overruns += 1
            self.fw.note_overrun()
            rx.clear_overrun()
            yield C.UART_OERR_HANDLE
        yield C.UART_OERR_CHECK + C.ISR_EPILOGUE

    def _frame(self, receiver):
        """ubx_frame(): a checked frame is in the receiver's buffer."""
        kind = NAV_KEYS.get((receiver.msg_class, receiver.msg_id, receiver.length))
        if kind is None:
            return                                       # a valid frame the firmware ignores
        buf = receiver.buf
        if kind == POSLLH:
            self.posllh = _POSLLH(buf)
        elif kind == VELNED:
            self.velned = _VELNED(buf)
        else:
            sol = self.sol = _SOL(buf)
            fix_ok = bool(sol.flags & 1)
            self.fix_ok = fix_ok and sol.gpsFix in FIX_TYPES_WITH_POSITION
            self.sol_tick = self.fw.telemetry.tick
            yield C.UBX_SOL_TICK
        self.nav_frames_kept += 1
        yield C.UBX_FRAME_STORE
        p, v, s = self.posllh, self.velned, self.sol
        if p is None or v is None or s is None:
            return
        itow = p.iTOW
        if v.iTOW != itow or s.iTOW != itow or itow == self.last_sent_itow:
            return
        self.last_sent_itow = itow
        payload = _PACK(
            itow_ms=itow, lat_1e7deg=p.lat, lon_1e7deg=p.lon, hmsl_mm=p.hMSL, hacc_mm=p.hAcc,
            vel_n_cms=_sat16(v.velN), vel_e_cms=_sat16(v.velE), vel_d_cms=_sat16(v.velD),
            fix_type=s.gpsFix if s.flags & 1 else 0, num_sv=s.numSV)
        packet = frame_packet(GPS_PACKET.signature, payload)
        yield C.GPS_PACKET_BUILD
        if self.fw.busy_wait_downlink:
            if self.fw.ring.post(packet):               # T1 sends it after the next IMU packet
                self.epochs_sent += 1
            else:
                self.epochs_dropped += 1
                self.fw.note_dropped_packet()
            return
        hal = self.hal
        saved = hal.cpu.ipl
        hal.set_ipl(self.critical_ipl)     # SET_AND_SAVE_CPU_IPL(saved, 3): T1 is the other producer
        ok = yield from self.fw.ring.push(packet)
        hal.set_ipl(saved)                 # RESTORE_CPU_IPL(saved)
        yield C.CRITICAL_SECTION
        if ok:
            self.epochs_sent += 1
        else:
            self.epochs_dropped += 1
            self.fw.note_dropped_packet()
