"""Memory flat in the flight's length (issue 10 item 4), as behaviour: what each of the bench's
recorders holds after 125 s of flight is no more than after 65 s, within a stated margin, once
every bounded window is full (the longest: the ground station's 60 s record of what it sent, for
its plausibility checks; the audits' 10 s); a recorder that kept something per sample would
hold about twice as much."""
import gc
import types

from firmware_emu.bench import Bench, load_scenario
from firmware_emu.bench.kernel.audit import PacketAudit
from firmware_emu.bench.kernel.line import LineSender
from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
from firmware_emu.bench.outputs.truth_record import TruthRecord
from firmware_emu.mcu.wire import Wire
from protocol import link
from protocol.log import LogWriter

_SHARED = (type, types.ModuleType, types.FunctionType, types.BuiltinFunctionType, types.CodeType,
           types.MethodType)


def held_objects(root, stop=()) -> int:
    """Objects reachable from `root` (classes, modules and functions, shared by everything,
    and the objects in `stop` are not followed)."""
    seen = {id(s) for s in stop}
    todo, n = [root], 0
    while todo:
        obj = todo.pop()
        if id(obj) in seen or isinstance(obj, _SHARED):
            continue
        seen.add(id(obj))
        n += 1
        todo.extend(gc.get_referents(obj))
    return n


def test_no_recorder_of_a_long_flight_grows_with_its_length(tmp_path):
    scenario = load_scenario("thesis-wind-3-30", [], duration_s=125.0)
    log = LogWriter(str(tmp_path / "flight.log"))
    peer = GroundStationPeer(scenario, log=log)
    bench = Bench(scenario, peer=peer,
                  taps={"radio-down": str(tmp_path / "down.bin"), "gps": str(tmp_path / "gps.bin")})
    truth = TruthRecord(bench.errors.references, path=tmp_path / "truth.csv")
    bench.lockstep.recorders.append(truth.record)
    # the recorders, each counted without the bench's shared parts (the MCU, the wires)
    # (a Wire keeps the frames its readers have not all taken, trimmed in chunks of 4096:
    # bounded, but it would swing the count by thousands with the trim's phase)
    stop = (bench, bench.mcu, bench.wires, *vars(bench.wires).values(), bench.board, bench.plant,
            bench.lockstep, bench.feed)
    recorders = {"truth": truth, "errors": bench.errors, "peer": peer, "taps": bench.taps,
                 "audit radio-down": bench.audits["radio-down"],
                 "audit radio-up": bench.audits["radio-up"], "gps monitor": bench._gps_parser,
                 "truth feed": bench.feed, "lockstep": bench.lockstep}
    try:
        bench.run(65.0)
        at65 = {k: held_objects(r, stop=tuple(s for s in stop if s is not r)) for k, r in recorders.items()}
        bench.run(125.0)
        at125 = {k: held_objects(r, stop=tuple(s for s in stop if s is not r)) for k, r in recorders.items()}
    finally:
        bench.close()
        truth.close()
        log.close()
    assert truth.rows is None and truth.count == 1251         # 10 Hz from t = 0, streamed, none kept
    for name in recorders:
        # bound: 10 % + 300 objects over the 65-s count (what is in flight at the moment
        # varies: packets within the audit's 10 s horizon, a partly parsed frame); 60 s more
        # of a row per 10 Hz sample would be 600 rows of >= 14 objects each
        assert at125[name] <= at65[name] * 1.1 + 300, (name, at65[name], at125[name])


def test_the_audit_keeps_a_silent_receivers_backlog_to_its_horizon_and_still_counts_it():
    fcy, baud = 7_372_800, 115200
    wire = Wire("src", fcy)
    sender = LineSender(wire, baud)
    now = [0]
    audit = PacketAudit("radio-up", wire, baud, link.LinkParser("up"), lambda: now[0], fcy,
                        horizon_s=1.0)
    packets = 0
    for k in range(400):                 # 40 s of a packet every 0.1 s, nothing accepted
        now[0] = sender.send(round(k * 0.1 * fcy), link.encode("MOTORS", motor1_permille=100, motor2_permille=-100, seq=k & 0xFF))
        packets += 1
        audit.drain()
        # at most the horizon's packets (10 at 10 Hz, plus the one completing) are kept
        assert len(audit._unclaimed) <= 11
    last = link.LinkParser("up").feed(link.encode("MOTORS", motor1_permille=100, motor2_permille=-100, seq=399 & 0xFF))[0]
    assert audit.delivered(last)         # the latest packet, within the horizon: genuine
    assert audit.stats["sent"] == packets     # every packet sent is counted, kept or not
