"""The VCD of a gondola run in the viewers: sigrok's decoders give the taps' bytes, GTKWave's
own converter reads every change, the save file groups what the VCD declares.

sigrok-cli and GTKWave are Debian packages (`apt-get install sigrok-cli gtkwave`), not Python
ones: without them these tests skip and say so. .ci/run does not install them (CI has python3
and make only); run them where they are installed.
"""
import functools
import re
import shutil
import subprocess

import numpy as np
import pytest
from vcd.reader import TokenKind, tokenize

from firmware_emu.mcu.trace.gtkw_save import gtkw_path

from .runs import CHECKOUT

SIGROK = shutil.which("sigrok-cli")
VCD2FST, FST2VCD = shutil.which("vcd2fst"), shutil.which("fst2vcd")
GTKWAVE, XVFB_RUN = shutil.which("gtkwave"), shutil.which("xvfb-run")
needs_sigrok = pytest.mark.skipif(SIGROK is None, reason="sigrok-cli is not installed (Debian: apt-get install sigrok-cli)")
needs_gtkwave = pytest.mark.skipif(VCD2FST is None or FST2VCD is None,
                                   reason="GTKWave's vcd2fst/fst2vcd are not installed (Debian: apt-get install gtkwave)")
# 10 MHz: the 1 ns VCD at 1 GHz is 3e9 samples for 3 s; every decoder here needs far less
# (115200 baud: 87 samples a bit; SCL at 100 kHz: 50 a half period; a 1 ms pulse: 10000)
DOWNSAMPLE = 100


@pytest.fixture
def run(airship_rig):
    return airship_rig(**CHECKOUT)


def _sigrok(vcd, decoders, annotations):
    """{instance: [annotation text, ...]} for `decoders` (each a -P spec), decoded together."""
    cmd = [SIGROK, "-I", f"vcd:downsample={DOWNSAMPLE}", "-i", str(vcd)]
    for d in decoders:
        cmd += ["-P", d]
    cmd += ["-A", annotations]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    rows = {}
    for line in out.stdout.splitlines():
        inst, _, text = line.partition(": ")
        rows.setdefault(inst, []).append(text.strip())
    return rows


def _uart_bytes(rows, inst):
    return bytes(int(x, 16) for x in rows.get(inst, []))


@functools.lru_cache(maxsize=4)
def _vcd_tokens(path):
    with open(path, "rb") as f:
        return list(tokenize(f))


def test_the_vcd_parses_whole_and_holds_multi_bit_values_as_reals_only(run):
    # pyvcd's tokenizer, an independent reader: every token, to the last timestamp
    toks = _vcd_tokens(str(run.vcd))
    decls = [t.var for t in toks if t.kind is TokenKind.VAR]
    assert {d.type_.value for d in decls} == {"wire", "real"}
    assert all(d.size == 1 for d in decls if d.type_.value == "wire")
    names = [d.reference for d in decls if d.type_.value == "wire"]
    assert len(names) == len(set(names)), "every 1-bit variable has a name of its own (sigrok's channels)"
    assert not [t for t in toks if t.kind is TokenKind.CHANGE_VECTOR], "no b-vectors: they stop libsigrok 0.5"
    last = max(t.time_change for t in toks if t.kind is TokenKind.CHANGE_TIME)
    assert last >= 3.0e9, "changes up to the end of the 3 s run"


def test_the_save_file_groups_exactly_the_signals_the_vcd_declares(run):
    text = open(gtkw_path(run.vcd)).read().splitlines()
    assert text[3] == '[dumpfile] "trace.vcd"' and '[savefile] "trace.gtkw"' in text
    toks = _vcd_tokens(str(run.vcd))
    scope, declared = [], set()
    for t in toks:
        if t.kind is TokenKind.SCOPE:
            scope.append(t.scope.ident)
        elif t.kind is TokenKind.UPSCOPE:
            scope.pop()
        elif t.kind is TokenKind.VAR:
            declared.add(".".join(scope + [t.var.reference]))
    shown, groups, depth = [], [], 0
    for i, line in enumerate(text):
        if line in ("@800200", "@1000200"):
            depth += 1 if line == "@800200" else -1
            assert depth in (0, 1) and text[i + 1].startswith("-")
            if line == "@800200":
                groups.append(text[i + 1][1:])
        elif line and line[0] not in "@-[*":
            shown.append(line.split("} ")[-1])
            assert depth == 1, f"{line} is outside a group"
    assert depth == 0
    assert sorted(shown) == sorted(declared), "each signal once, in one group"
    assert {"Interrupts", "Timers", "UARTs", "I2C", "PWM", "GPIO"} <= set(groups)
    assert "+{relay_motor1} pins.RF0" in text or "pins.RF0" not in declared
    assert "+{esc1} pins.PWM1H" in text


def _value_sequences(path):
    """{scope.name: [(time, value), ...]} of a VCD, as a waveform shows it: a change to the value
    a variable already has is no change, and of several changes at one time the last counts."""
    scope, name_of, seq, now = [], {}, {}, 0
    for t in _vcd_tokens(path):
        if t.kind is TokenKind.SCOPE:
            scope.append(t.scope.ident)
        elif t.kind is TokenKind.UPSCOPE:
            scope.pop()
        elif t.kind is TokenKind.VAR:
            name_of[t.var.id_code] = ".".join(scope + [t.var.reference])
        elif t.kind is TokenKind.CHANGE_TIME:
            now = t.time_change
        elif t.kind in (TokenKind.CHANGE_SCALAR, TokenKind.CHANGE_REAL):
            s = seq.setdefault(name_of[t.data.id_code], [])
            if s and s[-1][0] == now:
                s[-1] = (now, t.data.value)
                if len(s) > 1 and s[-2][1] == s[-1][1]:
                    s.pop()
            elif not s or s[-1][1] != t.data.value:
                s.append((now, t.data.value))
    return seq


@needs_gtkwave
def test_gtkwave_reads_every_change_of_the_vcd(run, tmp_path):
    # GTKWave's own VCD loader (vcd2fst) converts the file whole; fst2vcd writes it back: every
    # variable has the same waveform, change for change, to the last one
    fst, back = tmp_path / "t.fst", tmp_path / "back.vcd"
    r = subprocess.run([VCD2FST, str(run.vcd), str(fst)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    subprocess.run([FST2VCD, "-o", str(back), str(fst)], check=True, capture_output=True, timeout=600)
    ours, theirs = _value_sequences(str(run.vcd)), _value_sequences(str(back))
    assert set(ours) == set(theirs) and len(ours) > 40
    for name, waveform in ours.items():
        assert theirs[name] == waveform, name
    assert sum(len(w) for w in ours.values()) > 50_000


GTKWAVE_LIST_TRACES = """
set n [gtkwave::getTotalNumTraces]
for {set i 0} {$i < $n} {incr i} {
  puts "TRACE [format %x [gtkwave::getTraceFlagsFromIndex $i]] [gtkwave::getTraceNameFromIndex $i]"
}
gtkwave::/File/Quit
"""


@pytest.mark.skipif(GTKWAVE is None or XVFB_RUN is None,
                    reason="gtkwave or xvfb-run is not installed (Debian: apt-get install gtkwave xvfb)")
def test_gtkwave_opens_the_save_file_with_the_groups_and_the_board_s_names(run, tmp_path):
    script = tmp_path / "list.tcl"
    script.write_text(GTKWAVE_LIST_TRACES)
    out = subprocess.run([XVFB_RUN, "-a", GTKWAVE, "-S", str(script), str(gtkw_path(run.vcd))],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)   # found from the save file
    traces = [line.split(" ", 2)[1:] for line in out.stdout.splitlines() if line.startswith("TRACE ")]
    groups = [name for flags, name in traces if flags == "800200"]
    assert groups == ["Interrupts", "Timers", "UARTs", "I2C", "PWM", "GPIO", "Events"], out.stdout[-2000:]
    names = {name for flags, name in traces}
    assert {"from_gps", "to_radio", "esc1", "anemometer", "T1_ISR", "ipl"} <= names
    shown = [name for flags, name in traces if flags in ("28", "40020")]
    declared = [t for t in _vcd_tokens(str(run.vcd)) if t.kind is TokenKind.VAR]
    assert len(shown) == len(declared), "GTKWave shows every variable of the VCD"


@needs_sigrok
def test_sigrok_reads_the_whole_file(run):
    out = subprocess.run([SIGROK, "-I", f"vcd:downsample={DOWNSAMPLE}", "-i", str(run.vcd), "--show"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    n = int(re.search(r"Logic sample count: (\d+)", out.stdout).group(1))
    # to the last change (the frames announced before the end run a little past 3 s)
    assert 3.0e9 / DOWNSAMPLE <= n <= 3.01e9 / DOWNSAMPLE
    channels = re.findall(r"^- (\S+): logic", out.stdout, re.M)
    assert {"U1TX", "U1RX", "U2TX", "U2RX", "SCL", "SDA", "PWM1H", "PWM2H", "T1_ISR"} <= set(channels)


@needs_sigrok
def test_sigrok_s_uart_i2c_and_pwm_decoders_give_the_taps_bytes(run):
    t = run.trace
    rows = _sigrok(run.vcd, ["uart:rx=U1TX:baudrate=115200", "uart:rx=U1RX:baudrate=115200",
                             "uart:rx=U2RX:baudrate=57600", "uart:rx=U2TX:baudrate=57600",
                             "i2c:scl=SCL:sda=SDA", "pwm:data=PWM1H"],
                   "uart=rx-data,i2c=address-read:address-write:data-read:data-write,pwm=duty-cycle")
    # the UARTs: every frame on the pins, i.e. the taps' bytes plus those still on the line at the end
    for inst, pin, stream in (("uart-1", "U1TX", "radio-down@gondola"), ("uart-2", "U1RX", "radio-up"),
                              ("uart-3", "U2RX", "gps"), ("uart-4", "U2TX", "gps-tx")):
        got = _uart_bytes(rows, inst)
        assert got == t.line(pin).data, pin
        assert got[:len(run.taps[stream].data)] == run.taps[stream].data, pin
    assert len(_uart_bytes(rows, "uart-3")) > 1000
    # I2C: every address and data byte of the compass transactions, in order
    want = []
    for name in ("I2C.TX", "I2C.TX_NACK", "I2C.RX"):
        ev = t.events(name)
        want += list(zip(ev.cycles.tolist(), ev.values.tolist()))
    want = [v for _, v in sorted(want)]
    got = []
    for text in rows["i2c-1"]:
        kind, _, hexv = text.rpartition(": ")
        if not kind:
            continue            # the R/W bit's own annotation ("Write", "Read")
        v = int(hexv, 16)
        got.append((v << 1) | (kind == "Address read") if kind.startswith("Address") else v)
    assert got == want and len(got) > 50
    # PWM: the ESC's duty per 20 ms frame, to the 10 MHz samples' 0.1 us (5e-6 of a frame)
    starts, widths = t.pin("PWM1H").pulses()
    duty = [float(x.rstrip("%")) for x in rows["pwm-1"]]
    period = np.diff(starts)
    assert len(duty) == len(period)
    assert np.allclose(duty, 100 * widths[:-1] / period, atol=1e-3)


@needs_sigrok
def test_a_baud_mismatch_is_visible_on_the_rx_pin(airship_rig):
    # the GPS sends at 38400, UART2 samples at 57600: the UART takes in garbage with framing
    # errors; the U2RX pin shows the sender's frames, which sigrok decodes at 38400
    run = airship_rig("checkout", duration_s=1.5, taps=("gps",), trace=True, vcd=True,
                      overrides=("gps.time_to_first_fix_s=0.5", "gps.baud=38400"))
    t = run.trace
    line = t.line("U2RX")
    assert set(line.baud.tolist()) == {38400.0}
    rx = t.received("UART2")
    assert rx.framing_errors.any() and rx.data != line.ended_by(t.end_cycle).data[:len(rx)]
    rows = _sigrok(run.vcd, ["uart:rx=U2RX:baudrate=38400"], "uart=rx-data")
    got = _uart_bytes(rows, "uart-1")
    assert got == line.data and got[:len(run.taps["gps"].data)] == run.taps["gps"].data
    assert len(got) > 300
