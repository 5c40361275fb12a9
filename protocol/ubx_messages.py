"""UBX message layouts (data): the navigation output the gondola parses and the CFG/ACK exchange.

Field names, types and scales follow the u-blox protocol specification (ANTARIS 4 and u-blox 5
share these payloads; checked against pyubx2's ``ubxtypes_get.py``/``ubxtypes_poll.py``). A
message with several payload lengths (a poll and a set, or CFG-MSG's three forms) has one layout
per length; the length on the wire selects it.
"""
from __future__ import annotations

from typing import NamedTuple

from .layout import Field, Layout

__all__ = ["UbxMessage", "UBX_MESSAGES", "BY_NAME", "BY_KEY", "CLASS_ID_NAMES"]


class UbxMessage(NamedTuple):
    name: str
    msg_class: int
    msg_id: int
    layout: Layout


F = Field
_FIX_TYPES = "0 no fix, 1 dead reckoning, 2 2D, 3 3D, 4 GPS + dead reckoning, 5 time only"


def _m(name: str, cls: int, mid: int, *fields: Field) -> UbxMessage:
    return UbxMessage(name, cls, mid, Layout(name, fields))


UBX_MESSAGES: tuple[UbxMessage, ...] = (
    # -- NAV: the receiver's navigation solution (u-blox 5 spec sec NAV) ----------------------
    _m("NAV-POSLLH", 0x01, 0x02,
       F("iTOW", "U4", unit="ms", doc="GPS time of week of the navigation epoch"),
       F("lon", "I4", 1e-7, "deg", doc="longitude"),
       F("lat", "I4", 1e-7, "deg", doc="latitude"),
       F("height", "I4", 1, "mm", doc="height above the ellipsoid"),
       F("hMSL", "I4", 1, "mm", doc="height above mean sea level"),
       F("hAcc", "U4", 1, "mm", doc="horizontal accuracy estimate"),
       F("vAcc", "U4", 1, "mm", doc="vertical accuracy estimate")),
    _m("NAV-VELNED", 0x01, 0x12,
       F("iTOW", "U4", unit="ms", doc="GPS time of week of the navigation epoch"),
       F("velN", "I4", 1, "cm/s", doc="velocity north"), F("velE", "I4", 1, "cm/s", doc="east"),
       F("velD", "I4", 1, "cm/s", doc="down"),
       F("speed", "U4", 1, "cm/s", doc="3-D speed"),
       F("gSpeed", "U4", 1, "cm/s", doc="ground speed"),
       F("heading", "I4", 1e-5, "deg", doc="heading of motion"),
       F("sAcc", "U4", 1, "cm/s", doc="speed accuracy estimate"),
       F("cAcc", "U4", 1e-5, "deg", doc="course accuracy estimate")),
    _m("NAV-SOL", 0x01, 0x06,
       F("iTOW", "U4", unit="ms", doc="GPS time of week of the navigation epoch"),
       F("fTOW", "I4", 1, "ns", doc="fraction of iTOW, nominally -500000..500000 (the u-blox range; not checked on receipt)"),
       F("week", "I2", doc="GPS week"),
       F("gpsFix", "U1", doc=_FIX_TYPES),
       F("flags", "X1", bits=("gpsfixOK", "diffSoln", "wknSet", "towSet"), doc="fix flags"),
       F("ecefX", "I4", 1, "cm", doc="ECEF position"), F("ecefY", "I4", 1, "cm"),
       F("ecefZ", "I4", 1, "cm"),
       F("pAcc", "U4", 1, "cm", doc="3-D position accuracy estimate"),
       F("ecefVX", "I4", 1, "cm/s", doc="ECEF velocity"), F("ecefVY", "I4", 1, "cm/s"),
       F("ecefVZ", "I4", 1, "cm/s"),
       F("sAcc", "U4", 1, "cm/s", doc="speed accuracy estimate"),
       F("pDOP", "U2", 0.01, doc="position dilution of precision"),
       F("reserved1", "U1"),
       F("numSV", "U1", doc="satellites used in the solution"),
       F("reserved2", "U4")),
    _m("NAV-TIMEGPS", 0x01, 0x20,
       F("iTOW", "U4", unit="ms", doc="GPS time of week"),
       F("fTOW", "I4", 1, "ns", doc="fraction of iTOW, nominally -500000..500000 (the u-blox range; not checked on receipt)"),
       F("week", "I2", doc="GPS week"),
       F("leapS", "I1", 1, "s", doc="GPS - UTC leap seconds"),
       F("valid", "X1", bits=("towValid", "weekValid", "leapSValid"), doc="validity flags"),
       F("tAcc", "U4", 1, "ns", doc="time accuracy estimate")),
    # Polls: the same class/id with an empty payload asks the receiver for one message.
    _m("NAV-POSLLH-POLL", 0x01, 0x02),
    _m("NAV-VELNED-POLL", 0x01, 0x12),
    _m("NAV-SOL-POLL", 0x01, 0x06),
    _m("NAV-TIMEGPS-POLL", 0x01, 0x20),
    # -- CFG: how a host sets a receiver's port, rate and messages ----------------------------
    _m("CFG-PRT", 0x06, 0x00,
       F("portID", "U1", doc="0 DDC (I2C), 1 UART1, 2 UART2, 3 USB, 4 SPI"),
       F("reserved0", "U1"),
       F("txReady", "X2", doc="TX-ready pin (u-blox 6+; 0 on ANTARIS 4/u-blox 5)"),
       F("mode", "X4", doc="UART mode: bits 7:6 charLen (3 = 8 bit), 11:9 parity (4 = none), "
                           "13:12 nStopBits (0 = 1); 8N1 = 0x000008D0"),
       F("baudRate", "U4", 1, "bit/s"),
       F("inProtoMask", "X2", bits=("inUbx", "inNmea", "inRtcm"), doc="protocols accepted"),
       F("outProtoMask", "X2", bits=("outUbx", "outNmea"), doc="protocols sent"),
       F("flags", "X2", doc="reserved on ANTARIS 4/u-blox 5, sent as 0"),
       F("reserved5", "U2")),
    _m("CFG-PRT-POLL", 0x06, 0x00,
       F("portID", "U1")),
    _m("CFG-RATE", 0x06, 0x08,
       F("measRate", "U2", 1, "ms", doc="measurement period"),
       F("navRate", "U2", 1, "cycles", doc="measurements per navigation solution (1)"),
       F("timeRef", "U2", doc="0 UTC, 1 GPS time")),
    _m("CFG-RATE-POLL", 0x06, 0x08),
    _m("CFG-MSG", 0x06, 0x01,
       F("msgClass", "U1", doc="the message configured"), F("msgID", "U1"),
       F("rateDDC", "U1", doc="rate on each I/O target, in navigation solutions (0 = off)"),
       F("rateUART1", "U1"), F("rateUART2", "U1"), F("rateUSB", "U1"), F("rateSPI", "U1"),
       F("reserved", "U1")),
    _m("CFG-MSG-RATE", 0x06, 0x01,
       F("msgClass", "U1"), F("msgID", "U1"),
       F("rate", "U1", doc="rate on the port this message arrives on")),
    _m("CFG-MSG-POLL", 0x06, 0x01,
       F("msgClass", "U1"), F("msgID", "U1")),
    # -- ACK: the receiver's answer to every CFG input message ---------------------------------
    _m("ACK-ACK", 0x05, 0x01, F("clsID", "U1", doc="class of the CFG message acknowledged"),
       F("msgID", "U1", doc="its id")),
    _m("ACK-NAK", 0x05, 0x00, F("clsID", "U1", doc="class of the CFG message refused"),
       F("msgID", "U1", doc="its id")),
)

BY_NAME: dict[str, UbxMessage] = {m.name: m for m in UBX_MESSAGES}
# (class, id, payload length) -> message: the length on the wire selects the variant.
BY_KEY: dict[tuple[int, int, int], UbxMessage] = {
    (m.msg_class, m.msg_id, m.layout.size): m for m in UBX_MESSAGES}
# (class, id) -> the family name, for frames of a known id but an unknown length.
CLASS_ID_NAMES: dict[tuple[int, int], str] = {}
for _msg in UBX_MESSAGES:
    CLASS_ID_NAMES.setdefault((_msg.msg_class, _msg.msg_id), _msg.name.removesuffix("-POLL"))
assert len(BY_KEY) == len(UBX_MESSAGES), "two UBX variants share (class, id, length)"
