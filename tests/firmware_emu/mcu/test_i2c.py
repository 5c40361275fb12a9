"""I2C master facts (DS70135 sec 16; FRM sec 21)."""
import pytest

from firmware_emu.mcu import IDLE, MCU, I2CSlave

FCY = 7_372_800
BRG_100K = 66   # (Fcy/Fscl - Fcy/1 111 111) - 1 = 66.09 at 100 kHz
H = ((BRG_100K + 1) + FCY / 1_111_111) / 2   # half an SCL period, cycles


class Recorder(I2CSlave):
    def __init__(self, data=(0x0D, 0xAC), stretch=0):
        self.log = []
        self.data = list(data)
        self.stretch = stretch

    def i2c_address(self, read, cycle):
        self.log.append(("addr", read, cycle))
        return True

    def i2c_write(self, byte, cycle):
        self.log.append(("write", byte, cycle))
        return True

    def i2c_read(self, cycle):
        self.log.append(("read", cycle))
        return self.data.pop(0)

    def i2c_master_ack(self, ack, cycle):
        self.log.append(("ack", ack))

    def i2c_stop(self, cycle):
        self.log.append(("stop", cycle))

    def i2c_stretch_cycles(self, cycle):
        return self.stretch


def _run(ops, slave=None, address=0x21):
    m = MCU()
    if slave is not None:
        m.i2c.attach(address, slave)
    marks = {}
    got = []
    s = m.sfr

    def main():
        s.I2CBRG = BRG_100K
        s.I2CCON = 0x8000
        marks["start"] = m.now
        for op, arg in ops:
            if op == "TRN":
                s.I2CTRN = arg
            elif op == "ACK":
                s.I2CCON.ACKDT = arg
                s.I2CCON.ACKEN = 1
            else:
                s.set_field("I2CCON", op, 1)
            yield m.i2c.idle                  # while (I2CCON & 0x1F || I2CSTATbits.TRSTAT);
            if op == "RCEN":
                got.append(s.read("I2CRCV"))
            if op == "TRN":
                got.append(("ACKSTAT", s.I2CSTAT.ACKSTAT))
        marks["end"] = m.now
        while True:
            yield IDLE
    m.load(main)
    m.power_on()
    m.run_for(0.01)
    return m, marks, got


def _bus_cycles(halves):
    return sum(round(n * H) for n in halves)


def test_scl_rate_from_i2cbrg_is_100khz():
    m = MCU()
    m.sfr.I2CBRG = BRG_100K
    assert m.i2c.scl_hz() == pytest.approx(100_000, rel=0.002)   # 100.12 kHz: BRG is rounded


def test_write_of_two_bytes_takes_the_bus_time_brg_gives():
    slave = Recorder()
    m, marks, got = _run([("SEN", None), ("TRN", 0x42), ("TRN", 0x41), ("TRN", 0x57), ("PEN", None)], slave)
    assert marks["end"] - marks["start"] == _bus_cycles([2, 18, 18, 18, 3])
    # each byte is 9 SCL clocks: 9 / 100.12 kHz = 89.9 us
    assert _bus_cycles([18]) == pytest.approx(9 * FCY / m.i2c.scl_hz(), abs=1)
    assert [e[:2] for e in slave.log] == [("addr", False), ("write", 0x41), ("write", 0x57), ("stop", marks["end"])]
    assert got == [("ACKSTAT", 0)] * 3
    assert m.irq["MI2C"].flag == 1


def test_read_of_two_bytes_takes_the_bus_time_brg_gives():
    slave = Recorder(data=(0x0D, 0xAC))
    ops = [("SEN", None), ("TRN", 0x43), ("RCEN", None), ("ACK", 0), ("RCEN", None), ("ACK", 1), ("PEN", None)]
    m, marks, got = _run(ops, slave)
    assert marks["end"] - marks["start"] == _bus_cycles([2, 18, 16, 2, 16, 2, 3])
    assert got == [("ACKSTAT", 0), 0x0D, 0xAC]
    assert ("ack", True) in slave.log and ("ack", False) in slave.log


def test_absent_address_is_nacked():
    m, marks, got = _run([("SEN", None), ("TRN", 0x30 << 1), ("PEN", None)], slave=Recorder())
    assert got == [("ACKSTAT", 1)]


def test_clock_stretching_adds_the_slaves_hold_time():
    slave = Recorder(stretch=500)
    _, marks, _ = _run([("SEN", None), ("TRN", 0x42), ("TRN", 0x41), ("PEN", None)], slave)
    # stretch is asked before each byte the addressed slave takes part in (the data byte here)
    assert marks["end"] - marks["start"] == _bus_cycles([2, 18, 18, 3]) + 500


def test_write_while_busy_sets_iwcol():
    m = MCU()
    m.sfr.I2CBRG = BRG_100K
    m.sfr.I2CCON = 0x8000
    m.sfr.I2CCON.SEN = 1
    m.sfr.I2CTRN = 0x42
    assert m.sfr.I2CSTAT.IWCOL == 1


def test_illegal_brg_is_a_clear_error():
    m = MCU()
    m.sfr.I2CBRG = 1
    m.sfr.I2CCON = 0x8000
    with pytest.raises(ValueError, match="I2CBRG"):
        m.sfr.I2CCON.SEN = 1


# -- a line held low by a slave (the compass's fault target sda_low / scl_low) ------------------

def _held(line):
    """An MCU with the I2C master enabled at 100 kHz and `line` held low."""
    m = MCU()
    m.sfr.I2CBRG = BRG_100K
    m.sfr.I2CCON = 0x8000
    m.i2c.hold_low(line, True)
    return m


def test_scl_held_low_stalls_the_event_until_it_is_released_then_it_runs_its_whole_length():
    m = _held("SCL")
    m.sfr.I2CCON.SEN = 1
    m.run_for(0.005)
    assert m.sfr.I2CCON.SEN == 1 and not m.irq["MI2C"].flag        # never ends while held
    assert m.i2c.event_end_cycle() is None
    released = m.now
    m.i2c.hold_low("SCL", False)
    assert m.i2c.event_end_cycle() == released + round(2 * H)        # SEN: 2 half periods from now
    m.run_for(0.001)
    assert m.sfr.I2CCON.SEN == 0 and m.irq["MI2C"].flag


def test_i2cen_off_frees_a_master_stalled_by_scl():
    m = _held("SCL")
    m.sfr.I2CCON.SEN = 1
    m.sfr.I2CCON = 0
    m.sfr.I2CCON = 0x8000
    m.i2c.hold_low("SCL", False)
    m.run_for(0.001)
    assert not m.irq["MI2C"].flag and m.sfr.I2CCON.SEN == 0          # the stalled START is gone


@pytest.mark.parametrize("op", ["SEN", "PEN", "TRN"])
def test_sda_held_low_ends_each_event_in_a_bus_collision_after_half_a_period(op):
    m = _held("SDA")
    t0 = m.now
    if op == "TRN":
        m.sfr.I2CTRN = 0x42
    else:
        m.sfr.set_field("I2CCON", op, 1)
    assert m.i2c.event_end_cycle() == t0 + round(H)
    m.run_for(0.001)
    assert m.irq["MI2C"].flag and m.sfr.I2CSTAT.BCL == 1 and m.sfr.I2CSTAT.ACKSTAT == 1
    assert m.sfr.read("I2CCON") & 0x1F == 0 and m.i2c.bus_collisions == 1
    m.sfr.I2CSTAT.BCL = 0                                            # software clears BCL
    assert m.sfr.I2CSTAT.BCL == 0
