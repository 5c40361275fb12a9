"""A pseudo-terminal standing in for a serial port of the emulated hardware (serve mode).

`PtyPort()` opens a pty pair in raw mode (no echo, no line editing, 8-bit clean) and keeps its
own slave descriptor open, so that a peer may open, close and reopen `path` as often as it
likes: the master never sees EIO or a hang-up, and the bench never dies of a closed peer.

The consequence is that bytes written while no peer reads would pile up in the tty's input
queue and be delivered, stale, to the next peer that opens the port. A real serial line loses
what nobody listens to; so before each write, if more than `max_unread` bytes (default 4096,
0.36 s at 115200) are waiting unread on the slave side, they are flushed (tcflush) and counted
in `dropped_bytes`. A peer that reads at least every ~0.3 s never loses a byte.

The bench side can also pull the cable (`hang_up`, then `reconnect`; `airship-emu serve
--disconnect`): as a USB serial adapter unplugged and plugged in again looks to the ground
station. Hanging up closes both descriptors, so the peer's open port fails (EIO, or a read of
nothing that pyserial reports as a lost device) and the device node goes away; what the board
sends meanwhile is lost and counted (`lost_while_down`); reconnecting opens a new pty. The
kernel numbers the new one as it likes, so a port made with `link=PATH` keeps PATH a symlink to
whichever pty is current (removed while hung up, as the node of an unplugged adapter is): a
ground station pointed at PATH finds the port again by reopening it.
"""
from __future__ import annotations

import errno
import fcntl
import os
import struct
import termios
import tty

__all__ = ["PtyPort"]


def _set_raw(fd: int) -> None:
    tty.setraw(fd)
    attrs = termios.tcgetattr(fd)
    attrs[3] &= ~(termios.ECHO | termios.ICANON)
    termios.tcsetattr(fd, termios.TCSANOW, attrs)


class PtyPort:
    def __init__(self, name: str, max_unread: int = 4096, link: str | None = None):
        self.name = name
        self.max_unread = max_unread
        self.link = link            # a stable path, a symlink to the current pty (None: none)
        self.bytes_out = 0
        self.bytes_in = 0
        self.dropped_bytes = 0      # flushed unread (no peer reading) or refused by a full pty
        self.lost_while_down = 0    # written while hung up (hang_up .. reconnect)
        self.hangups = 0
        self.closed = False
        self.down = False
        self._open()

    def _open(self) -> None:
        self.master, self._slave = os.openpty()
        _set_raw(self._slave)
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self._slave)
        if self.link is not None:
            _point_link(self.link, self.path)

    def hang_up(self) -> None:
        """Pull the cable: the peer's port fails, its path goes away, later writes are lost."""
        if self.closed or self.down:
            return
        os.close(self.master)
        os.close(self._slave)
        self.down = True
        self.hangups += 1
        if self.link is not None:
            _remove_link(self.link)

    def reconnect(self) -> None:
        """Plug it in again: a new pty (its path may differ; `link` follows it)."""
        if self.closed or not self.down:
            return
        self._open()
        self.down = False

    def fileno(self) -> int:
        return self.master

    def unread(self) -> int:
        """Bytes written to the port that no peer has read yet."""
        buf = fcntl.ioctl(self._slave, termios.FIONREAD, b"\0\0\0\0")
        return struct.unpack("i", buf)[0]

    def write(self, data: bytes) -> int:
        """Write to the peer; bytes nobody reads are dropped (see the module doc)."""
        if not data or self.closed:
            return 0
        if self.down:
            self.lost_while_down += len(data)
            return 0
        waiting = self.unread()
        if waiting > self.max_unread:
            termios.tcflush(self._slave, termios.TCIFLUSH)
            self.dropped_bytes += waiting
        view = memoryview(data)
        sent = 0
        while view:
            try:
                n = os.write(self.master, view)
            except BlockingIOError:
                break
            except OSError as e:
                if e.errno in (errno.EIO, errno.EAGAIN):
                    break
                raise
            sent += n
            view = view[n:]
        self.dropped_bytes += len(view)
        self.bytes_out += sent
        return sent

    def read(self) -> bytes:
        """Whatever the peer has written since the last call (non-blocking)."""
        if self.closed or self.down:
            return b""
        chunks = []
        while True:
            try:
                data = os.read(self.master, 65536)
            except BlockingIOError:
                break
            except OSError as e:
                if e.errno == errno.EIO:
                    break
                raise
            if not data:
                break
            chunks.append(data)
        out = b"".join(chunks)
        self.bytes_in += len(out)
        return out

    def close(self) -> None:
        if not self.closed:
            if not self.down:
                os.close(self.master)
                os.close(self._slave)
            self.closed = True
            if self.link is not None:
                _remove_link(self.link)

    def stats(self) -> dict:
        out = {"path": self.path, "bytes_out": self.bytes_out, "bytes_in": self.bytes_in,
               "dropped_bytes": self.dropped_bytes}
        if self.hangups or self.link is not None:
            out.update(link=self.link, hangups=self.hangups, lost_while_down=self.lost_while_down)
        return out


def _point_link(link: str, target: str) -> None:
    """Make `link` a symlink to `target` in one step (a peer never sees it half made)."""
    tmp = f"{link}.{os.getpid()}.new"
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass
    os.symlink(target, tmp)
    os.replace(tmp, link)


def _remove_link(link: str) -> None:
    try:
        if os.path.islink(link):
            os.unlink(link)
    except FileNotFoundError:
        pass
