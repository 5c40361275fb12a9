"""The bench's simulation kernel: one virtual clock for the MCU, the plant and the lines.

  bench.py         Bench: everything wired; run(), summary(), close()
  build.py         build_bench: a Bench built before any output is touched (a refusal removes
                   its partial files)
  scenario.py      Scenario, load_scenario: top level and section dispatch
  params.py        [bench]: plant step, truth policy, peer slice
  seeds.py         device_seed(scenario_seed, name)
  lockstep.py      Lockstep: the plant step as a scheduler event, thrust held over the step
  truth_feed.py    TruthFeed.truth_at(t_s): held or interpolated truth between plant steps
  line.py          LineReceiver / LineSender: the bench's ends of a Wire
  taps.py          Tap, STREAMS: --tap STREAM=FILE
  faults.py        [faults]: timed fault switches
  audit.py         PacketAudit: what each receiver accepted against what was sent
  pacer.py         Pacer, WallClock (the only wall-clock reader)
"""
