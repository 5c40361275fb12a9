"""`airship-gs`: the ground station program.

    airship-gs --radio PORT [--camera PORT] [--log FILE] [--config FILE] [--tether-length M]
               [--heading-ts 0.5|1.0] [--heading-source compass|vane] [--link-timeout S]
               [--headless [--script FILE] [--status-rate HZ]]
    airship-gs export LOG --csv DIR
    airship-gs plot LOG --out DIR

PORT is anything pyserial opens: a pty path (`airship-emu serve` prints them), `/dev/ttyUSB0`,
`socket://localhost:5000`, `loop://`. Without --headless a terminal UI (textual) opens.
"""
from __future__ import annotations

import argparse
import io
import signal
import sys

from groundstation.config import ConfigError, GroundStationConfig, parse_heading_source

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (`airship-gs: ...`) and exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: {message} (see --help)\n")


def _baud(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of bits per second, "
                                         f"got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of bits per second, "
                                         f"got {value}")
    return value


MAX_STATUS_RATE_HZ = 100.0      # twice the fastest downlink packet (IMU, 50 Hz): more repeats itself


def _status_rate(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = None
    if value is None or not 0 <= value <= MAX_STATUS_RATE_HZ:      # (nan fails both)
        raise argparse.ArgumentTypeError(f"expected a rate 0..{MAX_STATUS_RATE_HZ:g} Hz (0: only "
                                         f"on 'status'), got {text!r}")
    return value


def _run_parser() -> argparse.ArgumentParser:
    ap = _Parser(
        prog="airship-gs", description="The airship's ground station (thesis 4.2), live.",
        epilog="Also: 'airship-gs export LOG --csv DIR' and 'airship-gs plot LOG --out DIR'. "
               "A port that cannot be opened yet (a missing device path, a socket with no "
               "server) is retried every second; settings that can never work (an unknown "
               "URL scheme, a baud rate <= 0) are refused at once, exit 2.")
    ap.add_argument("--radio", required=True, metavar="PORT",
                    help="the radio's serial port or pyserial URL (retried every second until "
                         "it opens)")
    ap.add_argument("--camera", metavar="PORT", help="the camera tracker's serial port or URL")
    ap.add_argument("--baud", type=_baud, default=115200, help="both ports' baud rate (115200)")
    ap.add_argument("--log", metavar="FILE", help="log every packet and controller sample")
    ap.add_argument("--config", metavar="FILE",
                    help="a TOML file with a [groundstation] table (a scenario file will do)")
    ap.add_argument("--tether-length", type=float, metavar="M", help="tether length in metres")
    ap.add_argument("--heading-ts", type=float, metavar="S", help="heading Ts: 0.5 or 1.0 s")
    ap.add_argument("--heading-source", metavar="SRC", help="compass or vane")
    ap.add_argument("--link-timeout", type=float, metavar="S",
                    help="seconds without valid telemetry before the link is lost (1.0)")
    ap.add_argument("--headless", action="store_true",
                    help="no terminal UI: commands from --script or stdin, JSON lines on stdout")
    ap.add_argument("--script", metavar="FILE", help="headless: run these commands ('-' = stdin)")
    ap.add_argument("--status-rate", type=_status_rate, default=0.0, metavar="HZ",
                    help="headless: print a status JSON line this often (0 = only on 'status')")
    return ap


def _config(args: argparse.Namespace) -> GroundStationConfig:
    config = (GroundStationConfig.from_toml_file(args.config) if args.config
              else GroundStationConfig())
    changes = {}
    if args.tether_length is not None:
        changes["tether_length_m"] = args.tether_length
    if args.heading_ts is not None:
        changes["heading_ts_s"] = args.heading_ts
    if args.heading_source is not None:
        changes["heading_source"] = parse_heading_source(args.heading_source, "--heading-source")
    if args.link_timeout is not None:
        changes["link_timeout_s"] = args.link_timeout
    if not changes:
        return config
    try:
        return config.replace(**changes)
    except ConfigError as exc:
        option = {"groundstation.tether_length_m": "--tether-length",
                  "groundstation.heading_ts_s": "--heading-ts",
                  "groundstation.link_timeout_s": "--link-timeout"}
        message = str(exc)
        for field, flag in option.items():
            message = message.replace(field, flag)
        raise ConfigError(message) from None


def _not_text(data: bytes) -> str | None:
    """Why `data` is not a UTF-8 text file (None if it is)."""
    nul = data.find(b"\0")
    if nul >= 0:
        return f"not a text file (a NUL byte at offset {nul})"
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        return f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
    return None


def run(argv: list[str]) -> int:
    from groundstation.links.serial_link import SerialLink
    args = _run_parser().parse_args(argv)
    try:
        config = _config(args)
    except ConfigError as exc:
        print(f"airship-gs: {exc}", file=sys.stderr)
        return EXIT_USAGE

    from groundstation.cli.headless import HeadlessRunner, LineSource, ListSource
    from groundstation.cli.script import ScriptError, parse_script

    for option, url in (("--radio", args.radio), ("--camera", args.camera)):
        problem = None if url is None else SerialLink.url_problem(url, args.baud)
        if problem is not None:
            print(f"airship-gs: {option} {url}: {problem}", file=sys.stderr)
            return EXIT_USAGE

    source = None
    if args.headless:
        if args.script and args.script != "-":
            try:
                with open(args.script, "rb") as f:
                    text = f.read()
            except OSError as exc:
                print(f"airship-gs: cannot read script {args.script}: {exc.strerror}",
                      file=sys.stderr)
                return EXIT_USAGE
            problem = _not_text(text)
            if problem is not None:
                print(f"airship-gs: --script {args.script}: {problem}", file=sys.stderr)
                return EXIT_USAGE
            try:
                source = ListSource(parse_script(io.StringIO(text.decode("utf-8")), args.script))
            except ScriptError as exc:
                print(f"airship-gs: {exc}", file=sys.stderr)
                return EXIT_USAGE
    elif args.script:
        print("airship-gs: --script needs --headless", file=sys.stderr)
        return EXIT_USAGE

    from groundstation.clock import WallClock
    from groundstation.core.station import GroundStation
    from groundstation.links.live import LiveStation

    clock = WallClock()
    core = GroundStation(config, clock)
    radio = SerialLink("radio", args.radio, baudrate=args.baud)
    camera = SerialLink("camera", args.camera, baudrate=args.baud) if args.camera else None
    live = LiveStation(core, radio, camera, clock)
    if args.log:
        try:
            live.start_logging(args.log)
        except (OSError, ValueError) as exc:
            print(f"airship-gs: cannot log to {args.log}: {exc}", file=sys.stderr)
            return EXIT_USAGE

    def on_sigterm(signum, frame):  # a clean stop (motors stopped, log closed) on kill
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_sigterm)
    try:
        if args.headless:
            if source is None:
                source = LineSource(sys.stdin)
            runner = HeadlessRunner(live, sys.stdout, sys.stderr,
                                    status_period_s=(1.0 / args.status_rate
                                                     if args.status_rate > 0 else None),
                                    fail_fast=isinstance(source, ListSource))
            return runner.run(source)
        from groundstation.ui.app import GroundStationApp
        GroundStationApp(live).run()
        return 0
    except KeyboardInterrupt:
        return 0
    finally:
        live.shutdown()


def export(argv: list[str]) -> int:
    ap = _Parser(prog="airship-gs export",
                 description="A flight log as four CSV files (IMU, GPS, camera, control and motors).")
    ap.add_argument("log", help="the flight log")
    ap.add_argument("--csv", required=True, metavar="DIR", help="folder for the CSV files")
    args = ap.parse_args(argv)
    from groundstation.flightlog.csv_export import export_csv
    done = _write_from_log("export", args.log, args.csv, export_csv)
    if done is None:
        return EXIT_USAGE
    report, _ = done
    for path, rows in report.files.items():
        print(f"{path}: {rows} rows")
    for line in report.damage:
        print(f"airship-gs export: warning: {line}", file=sys.stderr)
    return 0


def plot(argv: list[str]) -> int:
    ap = _Parser(prog="airship-gs plot", description="Thesis 4.3's graphs of a flight log, as PNG files.")
    ap.add_argument("log", help="the flight log")
    ap.add_argument("--out", required=True, metavar="DIR", help="folder for the PNG files")
    args = ap.parse_args(argv)
    from groundstation.flightlog.plots import plot_log
    done = _write_from_log("plot", args.log, args.out, plot_log)
    if done is None:
        return EXIT_USAGE
    paths, data = done
    for path in paths:
        print(path)
    for line in data.damage():
        print(f"airship-gs plot: warning: {line}", file=sys.stderr)
    return 0


def _write_from_log(command: str, log: str, out_dir: str, write):
    """`write(log, out_dir, data=...)`'s result and the log's LogReplay, or None after one line
    saying why not: an unreadable log, a file that is not a flight log (what --log refuses too:
    nothing to write), or a failure to write into `out_dir` (the log was read by then)."""
    from groundstation.flightlog.replay import NotAFlightLog
    data = _read_log(command, log)
    if data is None:
        return None
    try:
        return write(log, out_dir, data=data), data
    except NotAFlightLog as exc:
        print(f"airship-gs {command}: {exc}", file=sys.stderr)
    except OSError as exc:
        _cannot(command, "write", exc, out_dir)
    return None


def _read_log(command: str, path: str):
    """The log as a LogReplay (read as the export or the plots go, never whole), or None
    after saying why it cannot be read."""
    from groundstation.flightlog.replay import LogReplay
    try:
        return LogReplay(path)
    except OSError as exc:
        _cannot(command, "read", exc, path)
        return None


def _cannot(command: str, verb: str, exc: OSError, default_path: str) -> None:
    """One line naming the file the OS refused (exc.filename: the folder, a CSV file, the log)."""
    where = exc.filename if exc.filename is not None else default_path
    print(f"airship-gs {command}: cannot {verb} {where}: {exc.strerror or exc}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["export"]:
        return export(argv[1:])
    if argv[:1] == ["plot"]:
        return plot(argv[1:])
    return run(argv)


if __name__ == "__main__":
    sys.exit(main())
