"""Trust under radio faults, in the closed loop: bit errors and bursts on both radio directions
while the heading controller flies the fig 5.13 step. The receivers count the faults, no
corrupt packet reaches a controller (the bench compares every packet the ground station and the
firmware accepted with what the other end really sent: `trust.*.accepted_corrupt`), and the
loop still holds. And the audit itself is shown to see what Fletcher-8 lets through."""
import pytest

from tests.e2e.closed_loop_rig import first_time, fly, within

# Residual bit-error rate 1e-4 and a burst at one byte in 2000 (8 bits from a random bit on):
# about 3 % of IMU packets and 0.7 % of MOTORS are damaged by the bit errors alone (docs/protocol.md
# section 10), plus a burst every 0.17 s of traffic; Fletcher-8 lets 0.7 accepted corrupt
# packets an hour through at 1e-4, and no burst of up to 16 bits, so 0 is expected in 60 s.
FAULTS = ["radio.faults.bit_error_rate=1e-4", "radio.faults.burst_probability=5e-4"]


@pytest.fixture(scope="module")
def noisy():
    return fly("thesis-heading-step-50", 60.0, FAULTS)


def test_the_counters_rise_on_both_links(noisy):
    s = noisy.summary
    down = s["links"]["radio-down"]["peer"]
    # 3000 IMU packets in 60 s: a few per cent damaged (measured in this run: see the message)
    assert down["bad"] >= 30, down
    assert down["errors"]["checksum_errors"] > 0
    assert s["board"]["radio-down"]["bursts"] > 0 and s["board"]["radio-down"]["bits_flipped"] > 0
    # the firmware's own count of rejected commands (MOTORS at 10 Hz and more, 60 s)
    assert s["links"]["radio-up"]["firmware"]["bad"] >= 3, s["links"]["radio-up"]["firmware"]
    assert s["board"]["radio-up"]["bits_flipped"] > 0
    # the IMU counter shows the packets that never arrived whole
    assert down["missed_packets"] >= down["bad"] // 2


def test_no_corrupt_packet_was_accepted_by_either_end(noisy):
    trust = noisy.summary["trust"]
    for name in ("radio-down", "radio-up"):
        t = trust[name]
        assert t["accepted_corrupt"] == 0, t
        assert t["accepted_genuine"] == t["accepted"] > 0
    # everything the ground station used came from genuine packets: its good count (less what
    # its plausibility checks rejected) is the audit's
    c = noisy.peer.core.snapshot().radio_counters
    assert trust["radio-down"]["accepted"] == c.good - c.implausible
    assert noisy.summary["links"]["radio-down"]["peer"]["good"] == c.good


def test_the_loop_still_holds_through_the_faults(noisy):
    """The clean run reaches 2 deg 18.1 s after switch-on and keeps within 4 deg from 50 s (3.2
    measured; tests/e2e/test_closed_loop.py): a lost packet here and there changes a 0.5 s
    sample's compass reading by one 200 ms reading at most, so the same bounds hold."""
    err = noisy.heading_error()
    reached = first_time(err, lambda e: abs(e) < 2.0)
    assert 15.0 <= reached - 2.0 <= 25.0, reached
    assert max(abs(e) for e in within(err, 50.0, 60.0)) < 4.0
    assert noisy.summary["peer"]["link"]["radio_losses"] == 0, "no 1 s without a good packet"


def test_at_a_bit_error_rate_of_1e_2_what_fletcher_8_lets_through_is_rejected_by_the_station():
    """94 % of IMU packets are damaged at 1e-2 and Fletcher-8 passes 0.26 % of them (docs/
    protocol.md section 10: about 7 a minute). The station's plausibility checks
    (groundstation/plausibility.py) reject them, counted apart from the checksum errors, so
    the audit, which sees what the station accepted, finds next to none: the checks catch
    86 % of such packets at 1e-3 (docs/faults.md)."""
    f = fly("thesis-heading-step-50", 40.0, ["radio.faults.bit_error_rate=1e-2"])
    down = f.summary["trust"]["radio-down"]
    c = f.peer.core.snapshot().radio_counters
    assert c.implausible >= 1, c.implausible_checks        # 2 in this run (seed 1)
    assert down["accepted_corrupt"] <= max(1, 0.25 * c.implausible), (down, c.implausible_checks)
    assert down["accepted"] == c.good - c.implausible
    # each example (if any) is a whole packet that passed the parser: SIG0 .. STOP
    assert all(e.startswith("a5 ") and e.endswith(" 0a") for e in down["corrupt_examples"])


def _audited_run(scenario, overrides, seed, duration_s):
    """A run with a second audit on the packets the station's checks rejected: (the bench's
    audit of what the station accepted, [(packet, check, genuine?)] of what it rejected)."""
    from firmware_emu import board as wiring
    from firmware_emu.bench.kernel.audit import PacketAudit
    from firmware_emu.bench.kernel.bench import Bench
    from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
    from firmware_emu.bench.kernel.scenario import load_scenario
    from protocol import link
    s = load_scenario(scenario, overrides, duration_s=duration_s, seed=seed)
    peer = GroundStationPeer(s)
    bench = Bench(s, peer=peer)
    audit = PacketAudit("rejected", bench.wires.radio_down_gondola, wiring.RADIO_BAUD,
                        link.LinkParser("down"), lambda: bench.mcu.sched.now, bench.fcy_hz)
    rejected = []
    peer.core.add_rejected_listener(
        lambda port, p, t, check: port == "radio" and rejected.append((p, check, audit.delivered(p))))
    try:
        bench.run()
        accepted = bench.audits["radio-down"].stats
    finally:
        bench.close()
    return accepted, rejected, peer.core.snapshot()


@pytest.mark.parametrize("seed, checks", [(7, {"reset implausible"}),
                                          (59, {"cmd_bad", "tick backwards"})])
def test_the_damaged_imu_packets_of_issue_11_are_rejected(seed, checks):
    """Issue 11: at a bit error rate of 1e-3 on radio-down, corrupt IMU packets passed Fletcher-8
    (one with its tick going backwards). Reproduced with the rig: `airship-emu run --scenario
    checkout --peer groundstation --set 'script=[]' --set 'faults.events=[{at_s=0.0,
    target="radio-down", bit_error_rate=1e-3}]' --seed N --duration 30`; seed 7 gives a damaged
    packet that claims a reset (just_reset set, tick 31, seq 158), seed 59 one with its tick
    going backwards and one whose cmd_bad jumped. Every packet the checks rejected is a damaged
    one and none got through."""
    accepted, rejected, snap = _audited_run(
        "checkout", ["script=[]", 'faults.events=[{at_s=0.0, target="radio-down", '
                     'bit_error_rate=1e-3}]'], seed, 30.0)
    assert {check for _, check, _ in rejected} == checks
    assert all(not genuine for _, _, genuine in rejected)     # no good packet was rejected
    assert all(p.name == "IMU" for p, _, _ in rejected)
    assert accepted["accepted_corrupt"] == 0, accepted
    c = snap.radio_counters
    assert c.implausible == len(rejected) and c.checksum_errors > 100    # counted apart


@pytest.mark.parametrize("scenario", ["thesis-heading-step-50", "thesis-heading-step-120",
                                      "thesis-position-step-1m", "thesis-wind-3-30",
                                      "thesis-varied-wind", "gusty-0-4"])
def test_a_clean_built_in_flight_has_no_implausible_packet(scenario):
    """The checks reject no good packet: each built-in closed-loop scenario's first 20 s (the
    full flights, seeds 1 and 2, were checked the same way: docs/faults.md)."""
    f = fly(scenario, 20.0)
    snap = f.peer.core.snapshot()
    for counters in (snap.radio_counters, snap.camera_counters):
        assert counters.implausible == 0 and counters.resyncs == 0, counters
        assert counters.good > 900
