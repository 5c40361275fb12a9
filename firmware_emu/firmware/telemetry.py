"""T1, every 20 ms: the IMU packet, and the compass's turn on the I2C bus (thesis 4.1.1).

The ISR takes the ADC averages (analog.py), fills protocol's IMU layout, computes the
Fletcher-8, copies the packet into the downlink ring (downlink.py) and, after the packet is
queued so that the compass never delays it, lets the compass driver start this tick's bus
transaction (compass.py). Timer1: 1:64, PR1 = 2303 -> (2303 + 1) x 64 / 7.3728 MHz = 20 ms.

IMU status bits (protocol.link.STATUS), as this firmware sets them:
  gps_fix       the latest NAV-SOL has gpsfixOK and a 2D, 3D or GPS + dead-reckoning fix,
                and came less than gps_fix_max_age_ms ago (else the fix ages out: fix_ok = 0)
  compass_ok    the latest compass transaction succeeded and gave a heading in 0..3599
  motor_timeout the command watchdog has stopped the motors (also from reset to the first MOTORS)
  just_reset    during the first 50 packets (1 s) after any reset
  uart_overrun  a UART1 or UART2 receive overrun since the previous IMU packet
  tick_overrun  since the previous IMU packet, a downlink packet was dropped (ring full) or
                the tick's average did not have its 4 ADC scans
  anemo_stall   after the first second, no anemometer pulse since the T3 time-out (no pulse
                for more than 1 s: the period reads 0, wind 0 m/s)
"""
from protocol.link import (IMU, RESET_CAUSES, STATUS_ANEMO_STALL, STATUS_COMPASS_OK, STATUS_GPS_FIX,
                           STATUS_JUST_RESET, STATUS_MOTOR_TIMEOUT, STATUS_TICK_OVERRUN,
                           STATUS_UART_OVERRUN)

from .. import board
from . import costs as C
from .analog import SCANS_PER_TICK
from .framing import frame_packet
from .isr import isr
from .packing import payload_packer

PR1_20MS = 2303
T1CON_RUN = 0x8020         # TON, TCKPS = 10 (1:64)
JUST_RESET_PACKETS = 50
_PACK = payload_packer(IMU.layout)
_CAUSE_INDEX = {name: i for i, name in enumerate(RESET_CAUSES)}
# where each sensor's average is in the scan (board.ADC_CHANNELS order)
_GYRO, _ACCEL_X, _ACCEL_Y, _VANE, _GYRO_TEMP = (board.ADC_CHANNELS.index(ch) for ch in (
    board.ADC_GYRO_RATE, board.ADC_ACCEL_X, board.ADC_ACCEL_Y, board.ADC_WIND_VANE, board.ADC_GYRO_TEMP))


class Telemetry:
    def __init__(self, fw):
        self.fw = fw
        # T1 ticks (20 ms) after which a fix with no NAV-SOL since ages out, rounded up
        self.fix_max_age_ticks = -(-fw.params.gps_fix_max_age_ms // 20)
        self.init_ram()

    def init_ram(self):
        self.tick = 0
        self.seq = 0
        self.packets_built = 0
        self.packets_dropped = 0
        self.uart_overrun_latch = False
        self.tick_overrun_latch = False

    @isr("T1", prologue=C.ISR_PROLOGUE)
    def t1_isr(self):
        fw = self.fw
        self.tick += 1
        tick = self.tick
        yield C.T1_TICK_BOOKKEEPING
        avg, scans = yield from fw.analog.take_averages()
        if scans != SCANS_PER_TICK:
            self.tick_overrun_latch = True
        status = 0
        gps = fw.gps
        if gps.fix_ok:
            yield C.T1_GPS_FIX_AGE
            if ((tick - gps.sol_tick) & 0xFFFF) > self.fix_max_age_ticks:
                gps.fix_ok = False               # no NAV-SOL for too long: the fix ages out
                gps.fixes_aged_out += 1
            else:
                status |= STATUS_GPS_FIX
        if fw.compass.ok:
            status |= STATUS_COMPASS_OK
        if fw.motors.timed_out:
            status |= STATUS_MOTOR_TIMEOUT
        if tick <= JUST_RESET_PACKETS:
            status |= STATUS_JUST_RESET
        if self.uart_overrun_latch:
            status |= STATUS_UART_OVERRUN
        if self.tick_overrun_latch:
            status |= STATUS_TICK_OVERRUN
        if not fw.anemometer.have_reference and tick > JUST_RESET_PACKETS:
            status |= STATUS_ANEMO_STALL         # no pulse since the T3 time-out (anemometer.py)
        yield C.T1_ANEMO_STALL
        self.uart_overrun_latch = False
        self.tick_overrun_latch = False
        uplink, motors = fw.uplink, fw.motors
        overruns = uplink.overruns + gps.overruns
        payload = _PACK(
            seq=self.seq, status=status, tick=tick & 0xFFFF,
            accel_x_raw=avg[_ACCEL_X], accel_y_raw=avg[_ACCEL_Y], gyro_raw=avg[_GYRO],
            gyro_temp_raw=avg[_GYRO_TEMP], vane_raw=avg[_VANE], compass_tenths_deg=fw.compass.heading_tenths,
            anemo_period_ticks=fw.anemometer.period_ticks,
            motor1_permille=motors.applied[1], motor2_permille=motors.applied[2],
            cmd_good=uplink.good & 0xFFFF, cmd_bad=uplink.bad & 0xFFFF,
            gps_good=gps.good & 0xFFFF, gps_bad=gps.bad & 0xFFFF,
            reset_cause=_CAUSE_INDEX[fw.reset_cause],
            uart_overruns=overruns if overruns < 255 else 255)
        self.seq = (self.seq + 1) & 0xFF
        yield C.T1_FILL_FIELDS + C.T1_COUNTERS
        packet = frame_packet(IMU.signature, payload)
        yield C.T1_CHECKSUM
        self.packets_built += 1
        ring = fw.ring
        if fw.busy_wait_downlink:
            yield from ring.send_blocking(packet)        # the thesis's way (downlink.py)
            if ring.mailbox is not None:
                gps_packet, ring.mailbox = ring.mailbox, None
                yield from ring.send_blocking(gps_packet)
        else:
            queued = yield from ring.push(packet)
            if not queued:
                self.packets_dropped += 1
                self.tick_overrun_latch = True
        yield fw.compass.on_tick(tick)
        yield C.ISR_EPILOGUE
