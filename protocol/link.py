"""The ground link over the serial radio (thesis 4.1.7, 4.2.1): packet layouts and parsers.

Downlink (gondola UART1 TX -> ground station): IMU every T1 tick (50 Hz), GPS per receiver
epoch. Uplink (ground station -> gondola UART1 RX): MOTORS, RESET_PIC, RESET_COMPASS,
HEARTBEAT. Byte-level specification: docs/protocol.md "Ground link".

Every multi-byte field sits at an even payload offset (and SIG0 SIG1 keep that parity), so the
dsPIC's C struct needs no packing: 16-bit words must be word-aligned on the dsPIC30F.
"""
from __future__ import annotations

from typing import Any, Mapping

from .layout import Field as F
from .layout import Layout
from .sigframe import Packet, PacketTable, PacketType, SignatureParser

__all__ = [
    "DOWNLINK", "UPLINK", "LINK", "IMU", "GPS", "MOTORS", "RESET_PIC", "RESET_COMPASS",
    "HEARTBEAT", "RESET_PIC_MAGIC", "RESET_COMPASS_MAGIC", "STATUS", "RESET_CAUSES",
    "COMPASS_INVALID", "encode", "decode", "LinkParser",
]

#: IMU ``status`` bits (bit 0 first); bit 7 is reserved: sent as 0, ignored on receipt.
STATUS = ("gps_fix", "compass_ok", "motor_timeout", "just_reset", "uart_overrun", "tick_overrun",
          "anemo_stall", "")
STATUS_GPS_FIX = 1 << 0
STATUS_COMPASS_OK = 1 << 1
STATUS_MOTOR_TIMEOUT = 1 << 2
STATUS_JUST_RESET = 1 << 3
STATUS_UART_OVERRUN = 1 << 4
STATUS_TICK_OVERRUN = 1 << 5
STATUS_ANEMO_STALL = 1 << 6
#: IMU ``reset_cause``: the cause of the latest reset, from the dsPIC's RCON bits (DS70135 sec 19).
RESET_CAUSES = ("unknown", "power_on", "brown_out", "mclr", "watchdog", "software", "trap",
                "illegal_opcode")
COMPASS_INVALID = 0xFFFF
RESET_PIC_MAGIC = 0xB007       # wire bytes 07 B0
RESET_COMPASS_MAGIC = 0xC35A   # wire bytes 5A C3
_ADC = dict(lo=0, hi=1023, unit="ADC code")

IMU = PacketType("IMU", 0x49, Layout("IMU", (
    F("seq", "U1", doc="packet counter, +1 per IMU packet, wraps 255 -> 0"),
    F("status", "X1", bits=STATUS, doc="status bits, see the table below"),
    F("tick", "U2", unit="T1 ticks", doc="Timer1 ticks (20 ms) since reset, wraps"),
    F("accel_x_raw", "U2", **_ADC, doc="accelerometer x: mean of the tick's samples, truncated"),
    F("accel_y_raw", "U2", **_ADC, doc="accelerometer y"),
    F("gyro_raw", "U2", **_ADC, doc="yaw-rate gyro"),
    F("gyro_temp_raw", "U2", **_ADC, doc="gyro temperature"),
    F("vane_raw", "U2", **_ADC, doc="wind vane"),
    F("compass_tenths_deg", "U2", 0.1, "deg", lo=0, hi=3599, special=(COMPASS_INVALID,),
      doc="HMC6352 heading; 0xFFFF = no valid reading"),
    F("anemo_period_ticks", "U2", unit="T3 ticks", doc="anemometer pulse period in Timer3 ticks "
      "(1:256, 28.8 kHz at Fcy 7.3728 MHz); 0 = no pulse for more than 1 s"),
    F("motor1_permille", "I2", 0.1, "%", lo=-1000, hi=1000,
      doc="motor 1 (port) thrust as applied; sign = direction relay"),
    F("motor2_permille", "I2", 0.1, "%", lo=-1000, hi=1000, doc="motor 2 (starboard)"),
    F("cmd_good", "U2", doc="valid uplink packets since reset, wraps"),
    F("cmd_bad", "U2", doc="rejected uplink packets (every checksum, stop, signature or field error), wraps"),
    F("gps_good", "U2", doc="valid UBX frames from the receiver, wraps"),
    F("gps_bad", "U2", doc="rejected UBX frames (checksum and length errors), wraps"),
    F("reset_cause", "U1", lo=0, hi=len(RESET_CAUSES) - 1, doc="see the reset-cause table"),
    F("uart_overruns", "U1", doc="UART1 + UART2 receive overruns since reset, saturates at 255"),
)), doc="gondola sensors and state, every T1 tick (50 Hz)")

GPS = PacketType("GPS", 0x47, Layout("GPS", (
    F("itow_ms", "U4", unit="ms", doc="GPS time of week (NAV-POSLLH iTOW)"),
    F("lat_1e7deg", "I4", 1e-7, "deg", lo=-900_000_000, hi=900_000_000, doc="latitude"),
    F("lon_1e7deg", "I4", 1e-7, "deg", lo=-1_800_000_000, hi=1_800_000_000, doc="longitude"),
    F("hmsl_mm", "I4", unit="mm", doc="height above mean sea level"),
    F("hacc_mm", "U4", unit="mm", doc="horizontal accuracy estimate"),
    F("vel_n_cms", "I2", unit="cm/s", doc="NAV-VELNED velN, saturated to +-32767"),
    F("vel_e_cms", "I2", unit="cm/s", doc="velE, saturated"),
    F("vel_d_cms", "I2", unit="cm/s", doc="velD, saturated"),
    F("fix_type", "U1", lo=0, hi=5, doc="NAV-SOL gpsFix; 0 when gpsfixOK is clear"),
    F("num_sv", "U1", doc="satellites used (NAV-SOL numSV)"),
)), doc="one receiver epoch (NAV-POSLLH + NAV-VELNED + NAV-SOL of the same iTOW)")

MOTORS = PacketType("MOTORS", 0x4D, Layout("MOTORS", (
    F("motor1_permille", "I2", 0.1, "%", lo=-1000, hi=1000,
      doc="motor 1 thrust, per mille of full scale; sign = relay direction (+ forward)"),
    F("motor2_permille", "I2", 0.1, "%", lo=-1000, hi=1000, doc="motor 2"),
    F("seq", "U1", doc="command counter, wraps"),
)), doc="set both motors; repeated at 10 Hz by the ground station")

RESET_PIC = PacketType("RESET_PIC", 0x52, Layout("RESET_PIC", (
    F("magic", "U2", lo=RESET_PIC_MAGIC, hi=RESET_PIC_MAGIC, doc="must be 0xB007"),
)), doc="software reset of the dsPIC (RESET instruction)")

RESET_COMPASS = PacketType("RESET_COMPASS", 0x43, Layout("RESET_COMPASS", (
    F("magic", "U2", lo=RESET_COMPASS_MAGIC, hi=RESET_COMPASS_MAGIC, doc="must be 0xC35A"),
)), doc="re-initialise the HMC6352 compass")

HEARTBEAT = PacketType("HEARTBEAT", 0x48, Layout("HEARTBEAT", (
    F("gs_time_ms", "U4", unit="ms", doc="the ground station's clock, wraps"),
    F("seq", "U1", doc="heartbeat counter, wraps"),
)), doc="link keep-alive from the ground station, at least 1 Hz")

DOWNLINK = PacketTable("downlink", (IMU, GPS))
UPLINK = PacketTable("uplink", (MOTORS, RESET_PIC, RESET_COMPASS, HEARTBEAT))
#: Both directions (their signatures are distinct), e.g. for decoding a capture.
LINK = DOWNLINK + UPLINK
_TABLES = {"down": DOWNLINK, "up": UPLINK, "both": LINK}


def encode(name: str, fields: Mapping[str, Any] | None = None, /, **kw: Any) -> bytes:
    """A whole ground-link packet, e.g. ``encode("MOTORS", motor1_permille=250, motor2_permille=-250, seq=7)``."""
    return LINK.encode(name, fields, **kw)


def decode(packet: bytes) -> Packet:
    """Check and decode one whole ground-link packet (either direction)."""
    return LINK.decode(packet)


def LinkParser(direction: str = "both") -> SignatureParser:
    """A parser for one direction: ``"down"`` (ground station), ``"up"`` (gondola) or ``"both"``."""
    try:
        return SignatureParser(_TABLES[direction])
    except KeyError:
        raise ValueError(f"direction {direction!r}: expected 'down', 'up' or 'both'") from None
