"""airship-gs refuses bad input in one line, with the exit status, and loses nothing.

A table of bad inputs to every airship-gs command (live, export, plot). Each case runs in a
folder holding the outputs of an earlier session (a flight log, a CSV folder, a plot folder):
it must print exactly one line on stderr naming the option or file and the problem, exit with
the status in the table, and leave those earlier outputs byte for byte as they were. The live
cases are refused before any port is opened (settings that can never work are not retried).
"""
import re

import pytest

from protocol.control_record import CONTROL
from protocol.log import LogWriter

from groundstation.cli.main import main

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import imu_packet

BINARY = bytes(range(256)) * 4
LATIN1 = "heading on\n# caf\xe9\n".encode("latin-1")


def _flight_log(path, wrong_size_control: bytes | None = None) -> None:
    """A short flight; optionally with one control record (stream 4) of the wrong size."""
    rig = Rig(log=False, heading_on=True, heading_reference_deg=0.0)
    writer = LogWriter(str(path))
    rig.gs.start_logging(writer)
    for k in range(30):
        rig.radio(imu_packet(n=k, compass_tenths_deg=900), k * 0.02)
        rig.tick(k * 0.02)
    if wrong_size_control is not None:
        writer.write("control", 700_000, wrong_size_control)
    rig.gs.stop_logging()
    writer.close()


def _earlier(tmp_path):
    """An earlier session's outputs: (path -> bytes)."""
    _flight_log(tmp_path / "flight.log")
    (tmp_path / "csv").mkdir()
    (tmp_path / "csv" / "imu.csv").write_text("t [s]\n0.0\n")
    (tmp_path / "plots").mkdir()
    (tmp_path / "plots" / "heading.png").write_bytes(b"\x89PNG old")
    (tmp_path / "flight.txt").write_text("heading on\nquit\n")
    return {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}


# (case id, files to create {name: bytes}, argv with {d} for the folder, exit status, stderr)
CASES = [
    ("script not UTF-8", {"bad.txt": LATIN1},
     ["--radio", "loop://", "--headless", "--script", "{d}/bad.txt", "--log", "{d}/flight.log"],
     2, r"^airship-gs: --script .*bad.txt: not UTF-8 text \(byte 0xe9 at offset 16\)$"),
    ("script binary", {"bad.bin": BINARY},
     ["--radio", "loop://", "--headless", "--script", "{d}/bad.bin"],
     2, r"^airship-gs: --script .*bad.bin: not a text file \(a NUL byte at offset 0\)$"),
    ("script missing", {},
     ["--radio", "loop://", "--headless", "--script", "{d}/nope.txt"],
     2, r"^airship-gs: cannot read script .*nope.txt: No such file or directory$"),
    ("script bad line", {"bad.txt": b"heading on\nfly away\n"},
     ["--radio", "loop://", "--headless", "--script", "{d}/bad.txt"],
     2, r"^airship-gs: .*bad.txt:2: unknown command 'fly away'"),
    ("config not UTF-8", {"bad.toml": "[groundstation]\n# caf\xe9\n".encode("latin-1")},
     ["--radio", "loop://", "--config", "{d}/bad.toml", "--log", "{d}/flight.log"],
     2, r"^airship-gs: .*bad.toml: not UTF-8 text \(byte 0xe9 at offset 21\): a TOML file is expected$"),
    ("config binary", {"bad.toml": b"\xff\xfe" + BINARY},
     ["--radio", "loop://", "--config", "{d}/bad.toml"],
     2, r"^airship-gs: .*bad.toml: not UTF-8 text \(byte 0xff at offset 0\)"),
    ("config not TOML", {"bad.toml": b"[groundstation\n"},
     ["--radio", "loop://", "--config", "{d}/bad.toml"],
     2, r"^airship-gs: .*bad.toml: not valid TOML"),
    ("config bad value", {"bad.toml": b"[groundstation]\nposition_hold_s = -1\n"},
     ["--radio", "loop://", "--config", "{d}/bad.toml"],
     2, r"^airship-gs: groundstation.position_hold_s: expected a time >= 0 s"),
    ("config bad plausibility", {"bad.toml": b"[groundstation.plausibility]\nenabled = 1\n"},
     ["--radio", "loop://", "--config", "{d}/bad.toml"],
     2, r"^airship-gs: groundstation.plausibility.enabled: expected true or false, got 1$"),
    ("baud 0", {}, ["--radio", "loop://", "--baud", "0", "--log", "{d}/flight.log"],
     2, r"^airship-gs: argument --baud: expected a positive number of bits per second, got 0"),
    ("baud negative", {}, ["--radio", "loop://", "--baud=-5"],
     2, r"^airship-gs: argument --baud: expected a positive number of bits per second, got -5"),
    ("baud not a number", {}, ["--radio", "loop://", "--baud", "fast"],
     2, r"^airship-gs: argument --baud: expected a whole number of bits per second, got 'fast'"),
    ("radio unknown scheme", {}, ["--radio", "bogus://x", "--log", "{d}/flight.log"],
     2, r"^airship-gs: --radio bogus://x: invalid URL, protocol 'bogus' not known$"),
    ("camera unknown scheme", {}, ["--radio", "loop://", "--camera", "nope://y"],
     2, r"^airship-gs: --camera nope://y: invalid URL, protocol 'nope' not known$"),
    ("no radio", {}, ["--headless"],
     2, r"^airship-gs: the following arguments are required: --radio"),
    ("heading ts", {}, ["--radio", "loop://", "--heading-ts", "0.7"],
     2, r"^airship-gs: --heading-ts: expected 0.5 or 1"),
    ("script without headless", {}, ["--radio", "loop://", "--script", "{d}/flight.txt"],
     2, r"^airship-gs: --script needs --headless$"),
    ("export not a log", {"x.bin": BINARY}, ["export", "{d}/x.bin", "--csv", "{d}/csv"],
     2, r"^airship-gs export: .*x.bin: not a flight log"),
    ("export missing log", {}, ["export", "{d}/nope.log", "--csv", "{d}/csv"],
     2, r"^airship-gs export: cannot read .*nope.log: No such file or directory$"),
    ("plot not a log", {"x.bin": BINARY}, ["plot", "{d}/x.bin", "--out", "{d}/plots"],
     2, r"^airship-gs plot: .*x.bin: not a flight log"),
]


@pytest.mark.parametrize("files, argv, status, message",
                         [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_bad_input_is_one_line_and_an_exit_status_and_loses_nothing(
        tmp_path, capsys, files, argv, status, message):
    before = _earlier(tmp_path)
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    try:
        code = main([a.replace("{d}", str(tmp_path)) for a in argv])
    except SystemExit as exc:           # argparse's own exit (usage errors)
        code = exc.code
    err = capsys.readouterr().err
    assert code == status
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert re.search(message, lines[0]), lines[0]
    after = {p: p.read_bytes() for p in before}
    assert after == before                              # the earlier outputs, byte for byte


def test_export_reports_a_control_record_of_the_wrong_size(tmp_path, capsys):
    # a CONTROL record (stream 4) that is not CONTROL.size bytes is skipped and said so, not
    # dropped without a word; the rest of the log is exported
    path = tmp_path / "flight.log"
    _flight_log(path, wrong_size_control=b"\x00" * (CONTROL.size - 6))
    code = main(["export", str(path), "--csv", str(tmp_path / "csv")])
    out, err = capsys.readouterr()
    assert code == 0
    assert err.splitlines() == [
        f"airship-gs export: warning: 1 control record(s) of the wrong size skipped (the "
        f"first at 0.7 s: {CONTROL.size - 6} bytes, expected {CONTROL.size})"]
    assert (tmp_path / "csv" / "control.csv").exists() and "control.csv" in out
