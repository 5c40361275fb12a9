"""The trust audit: a packet a receiver accepted is genuine only if its sender sent exactly those
bytes; anything else that passed the checks is counted as accepted corrupt."""
from firmware_emu.bench.kernel.audit import PacketAudit
from firmware_emu.bench.kernel.line import LineSender
from firmware_emu.mcu.wire import Wire
from protocol import link

FCY = 7_372_800
BAUD = 115200


def _rig():
    wire = Wire("src", FCY)
    sender = LineSender(wire, BAUD)
    now = [0]
    audit = PacketAudit("radio-up", wire, BAUD, link.LinkParser("up"), lambda: now[0], FCY, horizon_s=2.0)
    return sender, audit, now


def _motors(seq, m1=100, m2=-100):
    return link.encode("MOTORS", motor1_permille=m1, motor2_permille=m2, seq=seq)


def test_genuine_packets_are_matched_and_a_valid_packet_never_sent_is_corrupt():
    sender, audit, now = _rig()
    sent = [_motors(k) for k in range(3)]
    end = sender.send(0, b"".join(sent))
    now[0] = end
    parser = link.LinkParser("up")
    for p in parser.feed(b"".join(sent)):
        assert audit.delivered(p)
    # a packet that passes every check but was never sent: what a corruption Fletcher-8 missed
    # looks like to the receiver
    forged = parser.feed(_motors(1, m1=900))[0]
    assert not audit.delivered(forged)
    s = audit.stats
    assert (s["sent"], s["accepted"], s["accepted_genuine"], s["accepted_corrupt"]) == (3, 4, 3, 1)
    assert s["corrupt_examples"] == [forged.raw.hex(" ")]


def test_a_packet_accepted_twice_is_genuine_only_as_often_as_it_was_sent():
    sender, audit, now = _rig()
    pkt = _motors(7)
    now[0] = sender.send(0, pkt)
    p = link.LinkParser("up").feed(pkt)[0]
    assert audit.delivered(p) and not audit.delivered(p)


def test_old_packets_are_forgotten_after_the_horizon():
    sender, audit, now = _rig()
    pkt = _motors(1)
    now[0] = sender.send(0, pkt)
    audit._take_source()
    now[0] += 3 * FCY       # 3 s later, past the 2 s horizon
    p = link.LinkParser("up").feed(pkt)[0]
    assert not audit.delivered(p), "a packet seconds old cannot still be on its way"
    assert audit._genuine == {} and len(audit._order) == 0
