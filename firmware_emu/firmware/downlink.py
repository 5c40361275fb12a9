"""The downlink transmitter: a RAM ring buffer drained by the U1TX interrupt.

Why not the thesis's way (T1 writing its packet to U1TXREG, busy-waiting on UTXBF): a 37-byte
packet takes 3.2 ms at 115200 baud, and a T1 ISR busy-waiting that long at priority 3 starves
U2RX (priority 2), whose 4-deep FIFO overruns after 5 bytes at 57600 (868 us). Here the
producers (T1 with the IMU packet, U2RX with the GPS packet) copy whole packets into the ring
and enable U1TX; the U1TX ISR (UTXISEL = 1: the flag rises when the transmit buffer empties)
refills the 4-deep FIFO, about 4 bytes per interrupt, and disables itself when the ring is empty;
the next producer restarts it with a software request.

Concurrency, as the C has it: one consumer (U1TX, level 1) and two producers (T1 at level 3 and
U2RX at level 2). The producers exclude each other: T1 cannot be preempted by U2RX, and U2RX
raises its IPL to T1's level while it copies (the critical section). A producer commits the new
head only after the copy, and the consumer owns the tail, so the consumer needs no lock (single
16-bit index stores are atomic on the dsPIC). A packet that does not fit is dropped whole and
counted (a partial packet would only be a checksum error for the ground station).

`downlink = "busy_wait"` (FirmwareParams) keeps the thesis's way for comparison: T1 writes the IMU
packet to U1TXREG itself, `while (U1STAbits.UTXBF);` before each byte, then the GPS packet if
U2RX has left one (a single-packet mailbox: a second epoch before T1 has sent the first is
dropped and counted). The U1TX interrupt is not used. At the thesis's GPS load this overruns
UART2 (tests/firmware_emu/firmware/test_overruns.py).
"""
from . import costs as C
from .isr import isr


class DownlinkRing:
    def __init__(self, fw):
        self.fw = fw
        hal = self.hal = fw.hal
        self.src = hal.source("U1TX")
        # U1STAbits.UTXBF and U1TXREG: the access paths, bound once (~2000 bytes per virtual s)
        self._utxbf = hal.field_reader("U1STA", "UTXBF")
        self._txreg = hal.writer("U1TXREG")
        self.init_ram(fw.params.tx_ring_bytes)

    def init_ram(self, size):
        self.mailbox = None      # busy_wait mode: the GPS packet waiting for T1
        self.buf = bytearray(size)
        self.mask = size - 1
        self.head = 0            # next free slot (producers)
        self.tail = 0            # next byte to send (consumer)
        self.packets_queued = 0
        self.packets_dropped = 0
        self.bytes_sent = 0

    @property
    def used(self):
        return (self.head - self.tail) & self.mask

    # -- producers (T1, U2RX) ------------------------------------------------------------------
    def push(self, packet):
        """Generator: copy `packet` into the ring (yielding the copy's cost) and enable U1TX.
        Returns True if queued, False if dropped for lack of room."""
        yield C.RING_SPACE_CHECK
        n = len(packet)
        if ((self.tail - self.head - 1) & self.mask) < n:
            self.packets_dropped += 1
            yield C.RING_DROP
            return False
        yield C.RING_COPY_PER_BYTE * n
        h = self.head
        size = self.mask + 1
        first = min(n, size - h)
        self.buf[h:h + first] = packet[:first]
        if first < n:
            self.buf[:n - first] = packet[first:]
        self.head = (h + n) & self.mask          # commit: the consumer may see it from now on
        self.packets_queued += 1
        src = self.src
        if not src.enabled:
            # The transmitter chain is stopped: start it with a software interrupt request
            # (IFS0bits.U1TXIF = 0; = 1; IEC0bits.U1TXIE = 1). Safe whatever the FIFO holds,
            # since the ISR writes only while UTXBF = 0; the flag is re-armed first so that the
            # request's latency counts from now, not from the idle flag of the last packet.
            hal = self.hal
            hal.clear_flag(src)
            hal.raise_flag(src)
            hal.set_enable(src, 1)
        yield C.RING_COMMIT
        return True

    # -- the thesis's way (downlink = "busy_wait") -----------------------------------------------------
    def send_blocking(self, packet):
        """Generator, in T1: write each byte to U1TXREG after waiting for room (UTXBF = 0)."""
        uart = self.fw.mcu.uart1
        room = uart.tx_not_full
        write = self.hal.write
        for b in packet:
            yield room                            # while (U1STAbits.UTXBF);
            write("U1TXREG", b)
            self.bytes_sent += 1
            yield C.BUSY_TX_PER_BYTE
        self.packets_queued += 1

    def post(self, packet):
        """U2RX in busy_wait mode: leave the packet for T1. Returns False if one is still waiting."""
        if self.mailbox is not None:
            self.packets_dropped += 1
            return False
        self.mailbox = packet
        return True

    # -- consumer: the U1TX ISR ------------------------------------------------------------------
    @isr("U1TX", prologue=C.ISR_PROLOGUE)
    def u1tx_isr(self):
        utxbf, txreg = self._utxbf, self._txreg
        buf = self.buf
        mask = self.mask
        while True:
            tail = self.tail
            if tail == self.head:
                self.hal.set_enable(self.src, 0)  # IEC0bits.U1TXIE = 0: nothing left to send
                yield C.U1TX_EMPTY
                break
            if utxbf():                           # U1STAbits.UTXBF: the FIFO is full, wait for
                yield C.SFR_READ_TEST             # the next interrupt
                break
            txreg(buf[tail])                      # U1TXREG = buf[tail]
            self.tail = (tail + 1) & mask
            self.bytes_sent += 1
            yield C.U1TX_PER_BYTE
        yield C.ISR_EPILOGUE
