"""One flight's metrics as the sweep records them, on flights whose answer the thesis gives."""
import math

from firmware_emu.bench.kernel.scenario import scenario_file
from firmware_emu.sweep.flight import fly


def test_the_saturation_seconds_of_fig_5_18s_step():
    # thesis 5.1.5, fig 5.18: -120 deg -> 0 with the Ts = 1.0 controller, switched on at 2 s;
    # docs/closed-loop.md: u1 is at its 1.8 Nm limit for the first 19 s, and 1.8 Nm is both
    # motors at full scale (motor 1 forward, motor 2 reverse); no position controller
    text = scenario_file("thesis-heading-step-120").read_text()
    out = fly(text, "thesis-heading-step-120", {}, 12.0, 1)
    m = out["metrics"]
    assert out["status"] == "ok"
    assert 9.0 <= m["yaw_saturated_s"] <= 10.0 + 1e-9       # from the first sample at 2 s to 12 s
    assert m["motor_saturated_s"] == m["yaw_saturated_s"]
    assert m["thrust_saturated_s"] == 0.0
    assert math.isnan(m["position_error_max_m"])             # no reference point held
    assert m["heading_error_max_deg"] == 120.0               # the step itself, at switch-on
    assert m["simulated_s"] == 12.0
    assert (m["packets_lost"], m["packets_bad"], m["corrupt_packets_accepted"]) == (0, 0, 0)


def test_weak_motors_saturate_the_thrust_and_a_lossy_radio_loses_packets():
    text = scenario_file("thesis-wind-3-30").read_text()
    weak = {"motors.max_forward_thrust_n": 0.3, "groundstation.mixer.max_forward_thrust_n": 0.3,
            "radio.faults.bit_error_rate": 1e-3}
    m = fly(text, "thesis-wind-3-30", weak, 15.0, 1)["metrics"]
    strong = fly(text, "thesis-wind-3-30", {}, 15.0, 1)["metrics"]
    # the drag of 3 m/s is about 9 x the 0.2 N of 1 m/s (docs/closed-loop.md): 2 x 0.3 N of
    # thrust cannot hold it, 2 x 2.1 N can
    assert m["thrust_saturated_s"] > 5.0 and strong["thrust_saturated_s"] == 0.0
    assert m["position_error_max_m"] > strong["position_error_max_m"]
    # bit errors on both radio directions: packets rejected, and missing from the counters
    assert m["packets_bad"] > 0 and m["packets_lost"] > 0
    assert strong["packets_bad"] == strong["packets_lost"] == 0
