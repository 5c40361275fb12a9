"""Interrupt controller and CPU facts (DS70135 sec 5; REFERENCE.md sec 2)."""
import pytest

from firmware_emu.mcu import IDLE, MCU, NoISRError, Wire
from tests.firmware_emu.mcu.conftest import make_mcu

LAT, RETFIE = 4, 3   # the model's defaults: entry latency and RETFIE cost, in cycles


def _prio(mcu, name, p):
    mcu.irq.set_priority(mcu.irq[name], p)
    mcu.irq.set_enable(mcu.irq[name], 1)


def _raise_at(mcu, cycle, name):
    mcu.sched.at(cycle, lambda: mcu.irq.raise_flag(mcu.irq[name]))


def _isr(mcu, name, cost, log):
    src = mcu.irq[name]

    def isr():
        log.append((name, "start", mcu.now))
        mcu.irq.clear_flag(src)
        yield cost
        log.append((name, "end", mcu.now))
    return isr


def test_low_priority_isr_is_preempted_by_a_higher_one_and_resumes_with_the_rest():
    log = []
    mcu = make_mcu()
    mcu.attach_isr("T1", _isr(mcu, "T1", 1000, log))
    mcu.attach_isr("T2", _isr(mcu, "T2", 50, log))
    _prio(mcu, "T1", 2)
    _prio(mcu, "T2", 5)
    _raise_at(mcu, 100, "T1")
    _raise_at(mcu, 500, "T2")
    mcu.run_until(5000)
    t2_done = 500 + LAT + 50 + RETFIE
    assert log == [("T1", "start", 100 + LAT), ("T2", "start", 500 + LAT), ("T2", "end", 500 + LAT + 50),
                   ("T1", "end", 100 + LAT + 1000 + (t2_done - 500))]
    st = mcu.stats().sources
    assert st["T2"].max_nesting == 2 and st["T1"].max_nesting == 1
    assert st["T1"].service_cycles_total == LAT + 1000 + RETFIE   # nested time is T2's, not T1's
    assert st["T2"].service_cycles_total == LAT + 50 + RETFIE


def test_equal_priorities_are_served_in_natural_order():
    log = []
    mcu = make_mcu()
    for name in ("T1", "T3"):
        mcu.attach_isr(name, _isr(mcu, name, 20, log))
        _prio(mcu, name, 4)
    # T3 (IRQ 7) raised first in the same cycle as T1 (IRQ 3): T1 wins, T3 follows after RETFIE
    mcu.sched.at(100, lambda: (mcu.irq.raise_flag(mcu.irq["T3"]), mcu.irq.raise_flag(mcu.irq["T1"])))
    mcu.run_until(1000)
    assert [e[:2] for e in log] == [("T1", "start"), ("T1", "end"), ("T3", "start"), ("T3", "end")]
    assert log[0][2] == 100 + LAT
    assert log[2][2] == 100 + LAT + 20 + RETFIE + LAT     # tail: T3 enters as T1's RETFIE ends
    assert mcu.stats().sources["T3"].latency_max_cycles == LAT + 20 + RETFIE + LAT


def test_requests_of_one_cycle_are_arbitrated_together():
    # a lower-priority request raised first in a cycle must not be entered ahead of a higher one
    log = []
    mcu = make_mcu()
    mcu.attach_isr("T1", _isr(mcu, "T1", 20, log))
    mcu.attach_isr("T2", _isr(mcu, "T2", 20, log))
    _prio(mcu, "T1", 2)
    _prio(mcu, "T2", 6)
    mcu.sched.at(100, lambda: (mcu.irq.raise_flag(mcu.irq["T1"]), mcu.irq.raise_flag(mcu.irq["T2"])))
    mcu.run_until(1000)
    assert [e[:2] for e in log] == [("T2", "start"), ("T2", "end"), ("T1", "start"), ("T1", "end")]
    assert mcu.stats().max_nesting == 1


def test_entry_latency_and_retfie_cost_are_the_stated_cycles():
    log = []
    mcu = make_mcu()
    mcu.attach_isr("T1", _isr(mcu, "T1", 10, log))
    _prio(mcu, "T1", 4)
    _raise_at(mcu, 1000, "T1")
    mcu.run_until(2000)
    st = mcu.stats()
    assert log[0] == ("T1", "start", 1000 + LAT)
    assert st.sources["T1"].latency_min_cycles == st.sources["T1"].latency_max_cycles == LAT
    assert st.sources["T1"].service_cycles_total == LAT + 10 + RETFIE
    assert st.idle_cycles == 2000 - (LAT + 10 + RETFIE)


def test_latency_parameters_are_named_and_configurable():
    mcu = MCU(entry_latency_cycles=5, retfie_cycles=2)
    times = []

    def main():
        while True:
            yield IDLE

    def t1():
        times.append(mcu.now)
        mcu.irq.clear_flag(mcu.irq["T1"])
        yield 1
    mcu.load(main, {"T1": t1})
    mcu.power_on()
    _prio(mcu, "T1", 3)
    _raise_at(mcu, 10, "T1")
    mcu.run_until(100)
    assert times == [15]


def test_disi_masks_levels_1_to_6_for_n_plus_1_cycles_but_not_level_7():
    log = []
    mcu = make_mcu()
    mcu.attach_isr("T1", _isr(mcu, "T1", 5, log))
    mcu.attach_isr("T2", _isr(mcu, "T2", 5, log))
    _prio(mcu, "T1", 6)
    _prio(mcu, "T2", 7)
    mcu.sched.at(100, lambda: mcu.cpu.disi(50))     # DISI #50 at cycle 100: masked until 151
    _raise_at(mcu, 110, "T1")
    _raise_at(mcu, 120, "T2")
    mcu.run_until(140)
    assert mcu.sfr.INTCON2.DISI == 1 and mcu.sfr.read("DISICNT") == 151 - 140 - 1
    mcu.run_until(1000)
    assert ("T2", "start", 120 + LAT) in log         # level 7 is not masked
    assert ("T1", "start", 151 + LAT) in log         # level 6 waits for DISI to expire
    assert mcu.sfr.INTCON2.DISI == 0



@pytest.mark.parametrize("from_a_routine", [False, True])
def test_writing_disicnt_0_ends_disi_and_lets_the_masked_request_in_at_once(from_a_routine):
    # DS70135 sec 5: DISICNT counts down the DISI; writing 0 ends it. A request masked by DISI
    # is then taken at that cycle, as when the count expires by itself.
    log = []

    def setup(m):
        m.cpu.disi(5000)                         # DISI #5000 at cycle 0: masked until 5001
        if from_a_routine:
            yield 100
            m.sfr.DISICNT = 0                     # main loop: DISICNT = 0 at cycle 100
    mcu = make_mcu(setup)
    mcu.attach_isr("T1", _isr(mcu, "T1", 5, log))
    _prio(mcu, "T1", 3)
    _raise_at(mcu, 50, "T1")
    if not from_a_routine:
        mcu.sched.at(100, lambda: mcu.sfr.write("DISICNT", 0))
    mcu.run_until(99)
    assert log == [] and mcu.sfr.INTCON2.DISI == 1
    mcu.run_until(3000)
    assert mcu.sfr.INTCON2.DISI == 0 and mcu.sfr.read("DISICNT") == 0
    assert log[0] == ("T1", "start", 100 + LAT)
    assert mcu.stats().sources["T1"].latency_max_cycles == 100 - 50 + LAT

def test_nstdis_disables_nesting():
    log = []
    mcu = make_mcu()
    mcu.sfr.INTCON1.NSTDIS = 1
    mcu.attach_isr("T1", _isr(mcu, "T1", 1000, log))
    mcu.attach_isr("T2", _isr(mcu, "T2", 10, log))
    _prio(mcu, "T1", 1)
    _prio(mcu, "T2", 7)
    _raise_at(mcu, 100, "T1")
    _raise_at(mcu, 200, "T2")
    mcu.run_until(600)
    assert mcu.cpu.ipl == 7                           # NSTDIS forces IPL 7 in any ISR
    mcu.run_until(5000)
    assert [e[:2] for e in log] == [("T1", "start"), ("T1", "end"), ("T2", "start"), ("T2", "end")]
    assert mcu.stats().max_nesting == 1


def test_priority_zero_or_ipl_blocks_and_lowering_ipl_lets_the_request_in():
    log = []
    mcu = make_mcu()
    mcu.attach_isr("T1", _isr(mcu, "T1", 5, log))
    _prio(mcu, "T1", 3)
    mcu.sched.at(50, lambda: mcu.sfr.SR.__setattr__("IPL", 3))   # main raises its IPL to 3
    _raise_at(mcu, 100, "T1")
    mcu.sched.at(300, lambda: mcu.sfr.SR.__setattr__("IPL", 0))
    mcu.run_until(1000)
    assert log[0] == ("T1", "start", 300 + LAT)


def test_flag_set_again_while_pending_counts_a_missed_event():
    log = []
    mcu = make_mcu()
    mcu.attach_isr("T1", _isr(mcu, "T1", 5, log))
    _prio(mcu, "T1", 3)
    mcu.cpu.disi(1000)
    _raise_at(mcu, 100, "T1")
    _raise_at(mcu, 200, "T1")
    mcu.run_until(3000)
    st = mcu.stats().sources["T1"]
    assert st.missed == 1 and st.count == 1
    assert st.latency_max_cycles == 1001 + LAT - 100   # from the first setting of the flag


def test_main_idle_resumes_after_each_isr_and_counts_as_idle():
    seen = []
    mcu = MCU()

    def main():
        while True:
            yield IDLE
            seen.append(mcu.now)
            yield 7
    mcu.load(main, {"T1": _isr(mcu, "T1", 30, [])})
    mcu.power_on()
    _prio(mcu, "T1", 1)
    for c in (100, 1000, 2000):
        _raise_at(mcu, c, "T1")
    mcu.run_until(3000)
    isr_cycles = LAT + 30 + RETFIE
    assert seen == [c + isr_cycles for c in (100, 1000, 2000)]
    st = mcu.stats()
    assert st.main_cycles == 3 * 7 and st.idle_cycles == 3000 - 3 * 7 - 3 * isr_cycles
    assert st.sources["T1"].cpu_load == pytest.approx(3 * isr_cycles / 3000, abs=1e-12)


def test_busy_wait_on_a_flag_is_interruptible_and_counts_as_busy():
    done = []
    mcu = MCU()

    def main():
        yield mcu.irq["T3"].flag_set           # while (!IFS0bits.T3IF);
        done.append(mcu.now)
        while True:
            yield IDLE
    mcu.load(main, {"T1": _isr(mcu, "T1", 100, [])})
    mcu.power_on()
    _prio(mcu, "T1", 2)
    _raise_at(mcu, 50, "T1")
    mcu.sched.at(80, lambda: mcu.irq.raise_flag(mcu.irq["T3"]))   # T3 disabled: only polled
    mcu.run_until(1000)
    assert done == [50 + LAT + 100 + RETFIE]   # noticed when T1 returns to main
    st = mcu.stats()
    assert st.main_cycles == 50        # main busy-polled from 0 to 50; T1 ran; the wait ended at its RETFIE
    assert st.idle_cycles == 1000 - done[0]


def test_register_layout_matches_the_data_sheet():
    mcu = make_mcu()
    sfr = mcu.sfr
    for i in range(6):
        assert sfr.read(f"IPC{i}") == 0x4444           # every priority resets to 4
    assert sfr.read("IPC6") == 0x4044                    # U2RX, U2TX, (bit 8..10 unused), C1
    assert sfr.read("IPC9") == 0x4000 and sfr.read("IPC10") == 0x4004   # PWM; QEI and FLTA
    sfr.bit.U2RXIE = 1
    assert sfr.read("IEC1") == 1 << 8                    # IRQ 24 = IEC1 bit 8
    sfr.IPC9.PWMIP = 7
    assert mcu.irq["PWM"].priority == 7 and mcu.irq["PWM"].irq == 39
    mcu.irq.raise_flag(mcu.irq["PWM"])
    assert sfr.read("IFS2") == 1 << 7
    sfr.write("IPC2", 0x1234)
    assert (mcu.irq["SPI1"].priority, mcu.irq["U1RX"].priority, mcu.irq["U1TX"].priority,
            mcu.irq["ADC"].priority) == (4, 3, 2, 1)


def test_an_interrupt_without_an_isr_is_a_clear_error():
    mcu = make_mcu()
    _prio(mcu, "INT0", 3)
    _raise_at(mcu, 10, "INT0")
    with pytest.raises(NoISRError, match="INT0"):
        mcu.run_until(100)


def _self_preempting_main(mcu, log, take_interrupt, before=lambda: None):
    """main takes an interrupt with its own register write (`take_interrupt()`), then yields costs;
    they must wait until the ISR has returned, not run underneath it."""
    def main():
        before()
        mcu.sfr.IPC0.T1IP = 3
        mcu.sfr.bit.T1IF = 1                      # flag pending, interrupt still disabled
        yield 5
        take_interrupt()
        log.append(("main", "after enable", mcu.now))
        yield 10
        log.append(("main", "after 10", mcu.now))
        yield 10
        log.append(("main", "after 20", mcu.now))
        while True:
            yield IDLE

    def t1():
        log.append(("T1", "start", mcu.now))
        mcu.sfr.bit.T1IF = 0
        yield 20
        log.append(("T1", "after 20", mcu.now))
        yield 20
        log.append(("T1", "end", mcu.now))
    mcu.load(main, {"T1": t1})


@pytest.mark.parametrize("how", ["enable", "lower_ipl"])
def test_an_interrupt_taken_by_the_routines_own_write_preempts_the_cost_that_follows(how):
    # IEC0bits.T1IE = 1 with T1IF pending, or SRbits.IPL = 0 ending a critical section: the request
    # is taken at that cycle (5); main's following `yield 10` runs after the ISR's RETFIE.
    log = []
    mcu = MCU()
    if how == "enable":
        _self_preempting_main(mcu, log, lambda: mcu.sfr.IEC0.__setattr__("T1IE", 1))
    else:
        def critical_section_begin():
            mcu.sfr.SR.IPL = 7
            mcu.sfr.IEC0.T1IE = 1                 # masked by IPL 7 until the section ends
        _self_preempting_main(mcu, log, lambda: mcu.sfr.SR.__setattr__("IPL", 0), critical_section_begin)
    mcu.power_on()
    mcu.run_until(200)
    isr_end = 5 + LAT + 40 + RETFIE
    assert log == [("main", "after enable", 5), ("T1", "start", 5 + LAT), ("T1", "after 20", 5 + LAT + 20),
                   ("T1", "end", 5 + LAT + 40), ("main", "after 10", isr_end + 10),
                   ("main", "after 20", isr_end + 20)]
    st = mcu.stats()
    assert st.sources["T1"].service_cycles_total == LAT + 40 + RETFIE
    assert st.main_cycles == 5 + 20 and st.idle_cycles == 200 - (5 + 20) - (LAT + 40 + RETFIE)


def test_an_isr_that_ends_right_after_taking_a_nested_interrupt_returns_after_it():
    # T1 raises T2's flag (higher priority) as its last action: T2 is entered at that cycle and
    # T1's RETFIE runs after T2 has returned.
    log = []
    mcu = make_mcu()
    t2src = mcu.irq["T2"]

    def t1():
        log.append(("T1", "start", mcu.now))
        mcu.irq.clear_flag(mcu.irq["T1"])
        yield 10
        mcu.irq.raise_flag(t2src)
    mcu.attach_isr("T1", t1)
    mcu.attach_isr("T2", _isr(mcu, "T2", 30, log))
    _prio(mcu, "T1", 2)
    _prio(mcu, "T2", 5)
    _raise_at(mcu, 100, "T1")
    mcu.run_until(1000)
    t2_start = 100 + LAT + 10 + LAT
    assert log == [("T1", "start", 100 + LAT), ("T2", "start", t2_start), ("T2", "end", t2_start + 30)]
    st = mcu.stats()
    assert st.sources["T1"].service_cycles_total == LAT + 10 + RETFIE
    assert st.sources["T2"].service_cycles_total == LAT + 30 + RETFIE
    assert st.sources["T2"].max_nesting == 2
    assert st.idle_cycles == 1000 - (LAT + 10 + RETFIE) - (LAT + 30 + RETFIE)
    assert mcu.cpu.in_service == [] and mcu.cpu.ipl == 0


@pytest.mark.parametrize("how", ["cost", "until", "retfie"])
def test_a_routine_whose_cost_ends_at_a_peripheral_event_continues_after_that_event(how):
    # Hardware events of a cycle run before the CPU resumes at that cycle (scheduler.py): a cost,
    # a wait or an ISR's RETFIE ends at cycle 100, where Timer1 sets T1IF (interrupt disabled,
    # polled), so main's code after the yield sees the flag. The CPU's inline shortcut must not run
    # ahead of such an event.
    from firmware_emu.mcu import Until
    seen = []
    mcu = MCU()

    def main():
        mcu.sfr.PR1 = 99
        mcu.sfr.T1CON = 0x8000                 # TMR1 from cycle 0: T1IF at 100, 200, ...
        yield 10                               # (power_on runs main outside run_until)
        if how == "retfie":
            yield IDLE                         # T2's ISR returns to main at 100
        else:
            yield 90 if how == "cost" else Until(100)
        seen.append((mcu.now, mcu.irq["T1"].flag))
        yield 99
        seen.append((mcu.now, mcu.irq["T1"].flag))   # 199: the second match is still ahead
        while True:
            yield IDLE

    def t2():
        mcu.irq.clear_flag(mcu.irq["T2"])
        yield 100 - 50 - LAT - RETFIE
    mcu.load(main, {"T2": t2})
    mcu.power_on()
    if how == "retfie":
        _prio(mcu, "T2", 3)
        _raise_at(mcu, 50, "T2")
    mcu.run_until(1000)
    assert seen == [(100, 1), (199, 1)]
    assert mcu.irq["T1"].missed == 9               # the matches at 200 .. 1000 found the flag set


def test_a_routine_woken_inside_a_peripheral_event_lets_that_event_finish_first():
    # main busy-waits on T1IF with T1's interrupt enabled. The wake-up comes from inside Timer1's
    # match event, which still has to raise the interrupt request at that cycle: main's next cost
    # must not let time run on before it. T1's ISR is entered LAT cycles after its flag, and
    # main's cost is served after the ISR.
    log = []
    mcu = MCU()
    s = mcu.sfr

    def main():
        s.PR1 = 1999                         # T1IF at 2000
        s.IPC0.T1IP = 3
        s.T1CON = 0x8000
        s.IEC0.T1IE = 1
        yield mcu.irq["T1"].flag_set
        log.append(("main woken", mcu.now))
        yield 500
        log.append(("main after 500", mcu.now))
        while True:
            yield IDLE

    def t1():
        log.append(("T1", mcu.now))
        s.bit.T1IF = 0
        yield 20
    mcu.load(main, {"T1": t1})
    mcu.power_on()
    mcu.run_until(3000)
    assert log == [("main woken", 2000), ("T1", 2000 + LAT), ("main after 500", 2000 + LAT + 20 + RETFIE + 500)]


def test_a_routine_woken_by_timer3_does_not_delay_the_adc_conversion_timer3_triggers():
    # The same with work after the flag in the timer's event: Timer3's match also starts the ADC
    # conversion (SSRC = 010). main, woken by T3IF, yields a cost; the conversion must still start
    # at the match (12 TAD = 384 cycles before its result), not after main's cost.
    mcu = MCU()
    s = mcu.sfr
    mcu.adc.attach(0, lambda t: 2.5)
    done = []

    def main():
        s.ADCON3 = 0x003F                    # TAD = 32 Tcy
        s.ADCON1 = 0x8044                    # ADON, SSRC = 010 (Timer3), ASAM
        s.PR3 = 1999                         # T3IF at 2000 (interrupt disabled: polled)
        s.T3CON = 0x8000
        yield mcu.irq["T3"].flag_set
        yield 1000
        done.append((mcu.now, mcu.adc.conversions))
        while True:
            yield IDLE
    mcu.load(main)
    mcu.power_on()
    mcu.run_until(5000)                      # one run: the inline shortcut may look up to 5000
    assert done == [(3000, 1)]               # converted 2000 .. 2384, seen by main at 3000
    assert mcu.sfr.read("ADCBUF0") == 512 and mcu.adc.conversions == 2   # and again at 4000
