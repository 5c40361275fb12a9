"""Every cost constant of firmware_emu/firmware/costs.py pinned through an effect measured on a
run: each ISR's service cycles (entry 4 + its yields + RETFIE 3, nested ISRs excluded, as the
MCU's statistics count them), the configuration time, the first IMU packet's latency, the CPU
load. Each expected figure is written out as the sum of the constants it is made of (the
derivations are in costs.py and docs/firmware.md "Cycle costs"), so a changed constant fails
here with the figure it moved, not only in a regenerable golden trace.

ENTRY, RETFIE: the MCU's (DS70135 sec 5, cycle-exact); every other number is a firmware estimate.
"""
import pytest

from firmware_emu.firmware import FirmwareParams
from protocol import ubx
from protocol.link import RESET_COMPASS_MAGIC, encode

from firmware_emu.firmware.ubx_receiver import UbxReceiver

from .rig import FCY, T1_CYCLES, Rig, ms, ubx_epoch
from .test_anemometer import pulses

ENTRY, RETFIE = 4, 3
BIG = ENTRY + 9 + 1 + 9 + RETFIE            # ISR_PROLOGUE, CLEAR_FLAG, ISR_EPILOGUE: 26
SMALL = ENTRY + 4 + 1 + 4 + RETFIE          # SMALL_ISR_PROLOGUE, CLEAR_FLAG, SMALL_ISR_EPILOGUE: 16
RX_ENTRY = BIG + 2                          # a UART RX ISR's frame with UART_OERR_CHECK: 28
LOOP = 3                                    # UART_RX_LOOP, on every byte
# UBX states: SYNC1 SYNC2 CLASS ID LEN1 LEN2 = 15 16 15 16 17 23, PAYLOAD 20, CK_A 14, CK_B 22
UBX_HEADER = (15 + 16 + 15 + 16 + 17 + 23) + 6 * LOOP
UBX_PER_PAYLOAD_BYTE = 20 + LOOP
UBX_CHECKSUM = 14 + 22 + 2 * LOOP
# command states: HUNT 15, SIG1 29 (28 unknown), PAYLOAD 20, CK_A 14, CK_B 14, STOP 13 + 7 per check
CMD_BYTES = {"HEARTBEAT": (15 + 29 + 5 * 20 + 14 + 14 + 13) + 10 * LOOP,
             "MOTORS": (15 + 29 + 5 * 20 + 14 + 14 + 13 + 2 * 7) + 10 * LOOP,
             "RESET_COMPASS": (15 + 29 + 2 * 20 + 14 + 14 + 13 + 7) + 7 * LOOP}
LINK_PACKET_DISPATCH = 10


def snapshot(rig):
    st = rig.mcu.stats()
    return {n: (s.count, s.service_cycles_total) for n, s in st.sources.items()}, st


def spent(before, after, source):
    """(entries, service cycles) of `source` between two snapshots."""
    c0, t0 = before[0].get(source, (0, 0))
    c1, t1 = after[0].get(source, (0, 0))
    return c1 - c0, t1 - t0


@pytest.fixture(scope="module")
def quiet_second():
    """One second of the firmware alone (compass on the bus, no GPS, no uplink)."""
    rig = Rig().power_on()
    rig.run_for(0.5)
    before = snapshot(rig)
    rig.run_for(1.0)
    return rig, before, snapshot(rig)


def test_configuration_time_pins_the_start_up_costs():
    # CRT0 600 + RESET_CAUSE_DECODE 16 + GPIO 4 pins x 2 SFR_WRITE(2) 16 + UARTs CALL_RETURN 5 +
    # 6 x 2 + ADC 6 x 2 + PWM 7 x 2 + IC1 2 + I2C 2 x 2 + 4 x PERIPHERAL_INIT_CALL(5) + timers 4 x 2
    # + priorities 10 x 2 + flags 3 + enables 3 x 2 + T3CON, T2CON 2 x 2 = 742 firmware cycles;
    # the compass's start-up write: I2C_STEP(6) per master event, polling MI2CIF until the bus
    # event ends (the I2C model's cycle-exact bus time at 100.1 kHz).
    without = Rig(compass=False).power_on()
    without.run_until(ms(1))
    # 3 events (START, the address NACKed, STOP): 3 x 6 + 829 cycles of bus
    assert without.fw.configured_cycle == 742 + 3 * 6 + 829 == 1589
    with_compass = Rig().power_on()
    with_compass.run_until(ms(1))
    # 6 events ('G' 0x74 <op mode>: START, 4 bytes, STOP): 6 x 6 + 2800 cycles of bus
    assert with_compass.fw.configured_cycle == 742 + 6 * 6 + 2800 == 3578


def test_t1_t2_adc_t3_pwm_mi2c_u1tx_service_cycles(quiet_second):
    rig, before, after = quiet_second
    # T2: SMALL frame + T2_START_SCAN 2 = 18, every 5 ms
    assert spent(before, after, "T2") == (200, 200 * (SMALL + 2))
    # ADC: BIG frame + SFR_WRITE 2 + 5 x ADC_PER_CHANNEL 4 + ADC_BOOKKEEPING 4 = 52
    assert spent(before, after, "ADC") == (200, 200 * (BIG + 2 + 5 * 4 + 4))
    # PWM: SMALL frame + PWM_FRAME 5 = 21 (no time-out: the motors were never commanded)
    assert spent(before, after, "PWM") == (50, 50 * (SMALL + 5))
    # T3: the anemometer's 1 s time-out, SMALL frame + T3_TIMEOUT 4 = 20
    assert spent(before, after, "T3") == (1, SMALL + 4)
    # MI2C: SMALL frame + MI2C_STEP 14 = 30, per bus event (5 reads x 7 events + 5 'A' x 4)
    assert spent(before, after, "MI2C") == (55, 55 * (SMALL + 14))
    # T1: BIG frame + T1_TICK_BOOKKEEPING 6 + T1_ADC_SNAPSHOT 24 + 5 x T1_AVERAGE_SHIFT 4 +
    # T1_FILL_FIELDS 40 + T1_COUNTERS 12 + T1_CHECKSUM (34 x FLETCHER_PER_BYTE 4 + LOOP_ITER 3 + 6)
    # + RING_SPACE_CHECK 8 + 37 x RING_COPY_PER_BYTE 5 + RING_COMMIT 3 + T1_COMPASS_SCHEDULE 10
    # + T1_ANEMO_STALL 3 + COMPASS_BUSY_TEST 2 (issue 11; T1_GPS_FIX_AGE 3 only while there is a
    # fix: none here) = 484, + CALL_RETURN 5 on the 10 ticks of 50 that start a compass transaction
    t1 = BIG + 6 + 24 + 5 * 4 + 40 + 12 + (34 * 4 + 3 + 6) + 8 + 37 * 5 + 3 + 10 + 3 + 2
    assert t1 == 484
    assert spent(before, after, "T1") == (50, 50 * t1 + 10 * 5)
    # U1TX: BIG frame per entry, U1TX_PER_BYTE 10 per byte, and each entry ends either on a full
    # FIFO (SFR_READ_TEST 2) or on an empty ring (U1TX_EMPTY 4, once per packet)
    entries, cycles = spent(before, after, "U1TX")
    assert entries == 500 and cycles == 500 * BIG + 50 * 37 * 10 + 450 * 2 + 50 * 4


def test_the_main_loop_costs_a_pass_per_interrupt_it_follows(quiet_second):
    rig, before, after = quiet_second
    main = after[1].main_cycles - before[1].main_cycles
    entries = sum(spent(before, after, s)[0] for s in after[0])
    # MAIN_LOOP_PASS 9 after every interrupt that returns to main (not after a nested or
    # tail-chained one): a whole number of passes, at most one per ISR entry
    assert main % 9 == 0 and entries // 2 < main // 9 <= entries


def test_the_cpu_load_of_the_quiet_second_is_the_sum_of_the_pinned_costs(quiet_second):
    rig, before, after = quiet_second
    busy = sum(spent(before, after, s)[1] for s in after[0])
    main = after[1].main_cycles - before[1].main_cycles
    elapsed = after[1].elapsed_cycles - before[1].elapsed_cycles
    assert busy == (200 * 18 + 200 * 52 + 50 * 21 + 20 + 55 * 30 + 50 * 484 + 50 + 32600)
    assert elapsed == FCY
    assert (busy + main) / elapsed == pytest.approx(0.0110, abs=0.0002)   # 1.10 % (main ~0.11 %)


def _service_for(source, send, settle_s):
    """(entries, service cycles) of `source` while `send(rig, cycle)` puts bytes on its line."""
    rig = Rig().power_on()
    rig.run_for(settle_s)
    before = snapshot(rig)
    end = send(rig, rig.mcu.now + ms(1))
    rig.run_until(end + ms(2))
    return spent(before, snapshot(rig), source)


def _u1rx_for(packet):
    return _service_for("U1RX", lambda rig, cycle: rig.send_up(packet, cycle), 0.1)


def test_u1rx_per_command_pins_the_command_receiver_s_state_costs():
    # one byte per ISR entry at 115200 (640 cycles apart, the ISR ~50)
    hb = encode("HEARTBEAT", gs_time_ms=5, seq=1)
    # + LINK_PACKET_DISPATCH 10 + HEARTBEAT_STORE 4
    assert _u1rx_for(hb) == (10, 10 * RX_ENTRY + CMD_BYTES["HEARTBEAT"] + LINK_PACKET_DISPATCH + 4)
    mo = encode("MOTORS", motor1_permille=100, motor2_permille=-100, seq=1)
    # + MOTOR_APPLY 2 x 28 + 4
    assert _u1rx_for(mo) == (10, 10 * RX_ENTRY + CMD_BYTES["MOTORS"] + LINK_PACKET_DISPATCH + 60) == (10, 579)
    rc = encode("RESET_COMPASS", magic=RESET_COMPASS_MAGIC)
    # + COMPASS_RESET_REQUEST 3
    assert _u1rx_for(rc) == (7, 7 * RX_ENTRY + CMD_BYTES["RESET_COMPASS"] + LINK_PACKET_DISPATCH + 3)
    # an unknown signature: HUNT 15, then CMD_SIG1_UNKNOWN 28
    assert _u1rx_for(b"\xa5\x41") == (2, 2 * RX_ENTRY + 15 + 28 + 2 * LOOP)


def _u2rx_for(data):
    return _service_for("U2RX", lambda rig, cycle: rig.send_gps_bytes(data, cycle), 0.05)


def test_u2rx_per_frame_and_per_epoch_pins_the_ubx_receiver_s_state_costs():
    def frame(n):
        return UBX_HEADER + n * UBX_PER_PAYLOAD_BYTE + UBX_CHECKSUM
    ack = ubx.encode("ACK-ACK", clsID=6, msgID=1)           # a valid frame the firmware ignores
    assert _u2rx_for(ack) == (10, 10 * RX_ENTRY + frame(2)) == (10, 488)
    # an epoch: the three NAV frames (28, 36, 52 payload bytes), UBX_FRAME_STORE 16 each, and at
    # the last the GPS packet: GPS_PACKET_BUILD 208 + RING_SPACE_CHECK 8 + 33 x RING_COPY_PER_BYTE
    # 5 + RING_COMMIT 3 + CRITICAL_SECTION 4, and UBX_SOL_TICK 1 (NAV-SOL's tick, issue 11)
    epoch = 140 * RX_ENTRY + frame(28) + frame(36) + frame(52) + 3 * 16 + 208 + 8 + 33 * 5 + 3 + 4 + 1
    assert _u2rx_for(ubx_epoch(1000)) == (140, epoch) == (140, 7511)
    # a length above the 64-byte buffer: rejected at LEN2, the 67 bytes after it hunted (SYNC1 15)
    over = ubx.encode_frame(0x01, 0x30, bytes(65))
    assert _u2rx_for(over) == (73, 73 * RX_ENTRY + UBX_HEADER + 67 * (15 + LOOP)) == (73, 3370)


def test_the_pwm_time_out_frame_costs_the_stop_writes():
    rig = Rig().power_on()
    rig.run_for(0.1)
    rig.send_up(encode("MOTORS", motor1_permille=100, motor2_permille=100, seq=1))
    rig.run_for(0.1)
    before = snapshot(rig)
    rig.run_for(0.6)                                      # the 500 ms time-out falls in here
    assert rig.fw.motors.timeouts == 1
    # 30 frames of 21, one of them + PWM_TIMEOUT_STOP 8
    assert spent(before, snapshot(rig), "PWM") == (30, 30 * (SMALL + 5) + 8)


def test_ic1_costs_the_capture():
    rig = Rig().power_on()
    rig.mcu.ic1.attach(pulses(0.1, 0.5, 3))
    rig.run_for(1.2)
    s = rig.mcu.stats().sources["IC1"]
    # SMALL frame + IC1_CAPTURE 8 = 24 per edge
    assert (s.count, s.service_cycles_total) == (3, 3 * (SMALL + 8))


def test_the_first_imu_packet_latency_pins_t1_s_path_to_the_ring_and_u1tx_s_first_write():
    rig = Rig().power_on()
    rig.run_for(0.03)
    start, _ = rig.imu()[0]
    # from T1's match: T1 to the end (484: the first tick starts the compass's 'A', + 5), RETFIE,
    # then U1TX (requested by the ring commit, pending meanwhile): entry 4, prologue + flag 10,
    # the first U1TXREG write at once; the start bit follows the write by the UART's own timing
    latency = start - (rig.fw.configured_cycle + T1_CYCLES)
    assert latency == 503


def _per_tick_t1(rig, ticks):
    """[(T1 service cycles, scans, packet dropped, compass transaction started)] per tick."""
    out = []
    tel, an = rig.fw.telemetry, rig.fw.analog
    for _ in range(ticks):
        before = snapshot(rig)
        dropped, bus = tel.packets_dropped, len(rig.compass.transactions)
        rig.run_for(T1_CYCLES / FCY)
        n, cycles = spent(before, snapshot(rig), "T1")
        if n == 1:
            out.append((cycles, an.last_scan_count, tel.packets_dropped - dropped,
                        len(rig.compass.transactions) > bus))
    return out


def test_t1_averages_with_a_divide_when_a_tick_had_other_than_4_scans():
    # An ADC ISR slowed to 6 ms leaves some ticks with 2 scans: T1_AVERAGE_DIVIDE 22 per channel
    # instead of T1_AVERAGE_SHIFT 4; + CALL_RETURN 5 on a tick that starts a compass transaction
    rig = Rig(FirmwareParams(slow_routine="ADC", slow_routine_cycles=ms(6))).power_on()
    rig.run_for(0.11)
    seen = [t for t in _per_tick_t1(rig, 30) if not t[2]]
    scans_seen = {scans for _, scans, _, _ in seen}
    assert 4 in scans_seen and scans_seen - {0, 4}
    for cycles, scans, _, started in seen:
        average = 5 * (4 if scans == 4 else 22) if scans else 0
        assert cycles == 484 - 5 * 4 + average + 5 * started, (cycles, scans, started)


def test_a_packet_that_does_not_fit_the_ring_costs_the_drop_instead_of_the_copy():
    # A U1TX slowed to 3 ms fills the ring: RING_DROP 4 instead of 37 x RING_COPY_PER_BYTE 5 +
    # RING_COMMIT 3
    rig = Rig(FirmwareParams(slow_routine="U1TX", slow_routine_cycles=ms(3))).power_on()
    rig.run_for(0.11)
    seen = [t for t in _per_tick_t1(rig, 30) if t[1] == 4]
    assert any(d for _, _, d, _ in seen) and not all(d for _, _, d, _ in seen)
    for cycles, _, dropped, started in seen:
        assert cycles == (484 - 37 * 5 - 3 + 4 if dropped else 484) + 5 * started


class _RecordingUbxReceiver(UbxReceiver):
    """The firmware's receiver, recording the cost of every byte it ran."""
    __slots__ = ("costs",)

    def byte(self, b):
        c = UbxReceiver.byte(self, b)
        self.costs.append(c)
        return c


def test_an_overrun_costs_the_oerr_handling():
    # T1 slowed by 1.5 ms holds U2RX off longer than UART2's 5-byte budget: bytes are lost, so
    # the receiver's states are whatever the damaged stream makes them; they are recorded, and
    # the rest of U2RX's time must be the entries' frames, the NAV frames' stores, the GPS
    # packets' work and UART_OERR_HANDLE 6 per overrun
    rig = Rig(FirmwareParams(slow_routine="T1", slow_routine_cycles=ms(1.5)))
    rx = rig.fw.gps.receiver = _RecordingUbxReceiver()
    rx.costs = []
    rig.power_on()
    rig.feed_gps_epochs(0.06, 0.25, 4)
    rig.run_for(1.1)
    gps = rig.fw.gps
    assert gps.overruns >= 1
    s = rig.mcu.stats().sources["U2RX"]
    expected = (s.count * RX_ENTRY + sum(rx.costs) + len(rx.costs) * LOOP + 16 * gps.nav_frames_kept
                + gps.epochs_sent * (208 + 8 + 33 * 5 + 3 + 4) + 6 * gps.overruns)
    assert s.service_cycles_total == expected


def test_the_busy_waiting_t1_leaves_the_isr_a_fixed_time_after_its_last_write(tmp_path):
    # downlink = "busy_wait": T1 waits on UTXBF before each byte, so its writes follow the UART;
    # after the last write: BUSY_TX_PER_BYTE 6, the compass decision 10 + 2 (+ CALL_RETURN 5 when it
    # starts a transaction), ISR_EPILOGUE 9, RETFIE 3
    from firmware_emu.mcu.trace.reader import trace_text
    rig = Rig(FirmwareParams(downlink="busy_wait"))
    path = str(tmp_path / "busy.trc")
    rig.mcu.trace_to(path)
    rig.power_on()
    rig.run_for(0.25)
    rig.mcu.stop_trace()
    last_write, gaps = None, []
    for line in trace_text(path):
        parts = line.split()
        if len(parts) >= 3 and parts[1] == "BYTE" and parts[2] == "uart1.tx":
            last_write = int(parts[0])
        elif len(parts) >= 3 and parts[1] == "ISR_EXIT" and parts[2] == "irq.T1" and last_write:
            gaps.append(int(parts[0]) - last_write)
            last_write = None
    assert len(gaps) >= 11 and set(gaps) == {6 + 12 + 9 + 3, 6 + 12 + 5 + 9 + 3}
