"""``python -m protocol decode {ubx,link,camera,log,plant} FILE|-``: a capture as JSON lines.

One JSON object per frame (in stream order, with its byte offset), then one ``{"stats": ...}``
object. Non-finite floats print as null (JSON has no NaN).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, BinaryIO, Callable, Iterator

from . import camera, link, log, plantlink, ubx
from .log import LogRecord, decode_record
from .plantlink import PlantFrame
from .sigframe import Packet
from .ubx import UbxFrame

CHUNK = 1 << 16


def _clean(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, (tuple, list)):
        return [_clean(x) for x in v]
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    return v


def _ubx_json(f: UbxFrame) -> dict[str, Any]:
    out: dict[str, Any] = {"offset": f.offset, "name": f.name, "class": f.msg_class, "id": f.msg_id,
                           "length": len(f.payload), "fields": f.fields}
    layout = ubx.layout_for(f)
    if layout is None:
        out["payload"] = f.payload.hex()
    else:
        flags = layout.flags(f.fields)
        if flags:
            out["bits"] = flags
    return out


def _packet_json(table) -> Callable[[Packet], dict[str, Any]]:
    def convert(p: Packet) -> dict[str, Any]:
        out: dict[str, Any] = {"offset": p.offset, "name": p.name, "fields": p.fields}
        flags = table.by_name[p.name].layout.flags(p.fields)
        if flags:
            out["bits"] = flags
        return out
    return convert


def _log_json(r: LogRecord) -> dict[str, Any]:
    out: dict[str, Any] = {"offset": r.offset, "stream": r.stream, "stream_id": r.stream_id,
                           "t_us": r.t_us, "length": len(r.data)}
    try:
        content = decode_record(r)
    except ValueError as exc:          # a control record of the wrong size
        content, out["error"] = None, str(exc)
    if isinstance(content, dict):
        out["fields"] = content
    elif isinstance(content, str):
        out["text"] = content
    else:
        out["data"] = r.data.hex()
    return out


def _plant_json(f: PlantFrame) -> dict[str, Any]:
    return {"offset": f.offset, "name": f.name, "fields": f.fields}


def _decoder(kind: str, direction: str):
    if kind == "ubx":
        return ubx.UbxParser(), _ubx_json
    if kind == "link":
        parser = link.LinkParser(direction)
        return parser, _packet_json(parser.table)
    if kind == "camera":
        return camera.CameraParser(), _packet_json(camera.CAMERA)
    if kind == "log":
        return log.LogParser(), _log_json
    return plantlink.PlantLinkParser(), _plant_json


def decode_stream(kind: str, stream: BinaryIO, direction: str | None = None) -> Iterator[dict[str, Any]]:
    """The JSON objects ``decode`` prints: one per frame, then ``{"stats": ...}``.

    ``direction`` ("down", "up", default both) is the link's only; any other kind refuses it
    with ``ValueError`` rather than ignore it.
    """
    if direction is not None and kind != "link":
        raise ValueError(f"direction applies to link captures only, not to {kind}")
    parser, convert = _decoder(kind, direction or "both")
    for chunk in iter(lambda: stream.read(CHUNK), b""):
        for frame in parser.feed(chunk):
            yield convert(frame)
    for frame in parser.finish():
        yield convert(frame)
    stats = parser.stats
    if parser.last_error:
        stats["last_error"] = parser.last_error
    yield {"stats": stats}


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit 2 (the subcommand's parser too)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see --help)\n")


def main(argv: list[str] | None = None) -> int:
    ap = _Parser(prog="python -m protocol", description="Decode captures of the rig's byte streams.")
    sub = ap.add_subparsers(dest="command", required=True)
    dec = sub.add_parser("decode", help="print one JSON object per frame and a final stats object")
    dec.add_argument("kind", choices=("ubx", "link", "camera", "log", "plant"))
    dec.add_argument("file", help="capture file, or - for standard input")
    dec.add_argument("--direction", choices=("down", "up", "both"), default=None,
                     help="link only: which direction's packets to accept (default both)")
    args = ap.parse_args(argv)
    if args.direction is not None and args.kind != "link":
        dec.error(f"--direction applies to decode link only, not to decode {args.kind}")

    if args.file == "-":
        stream: BinaryIO = sys.stdin.buffer
    else:
        try:
            stream = open(args.file, "rb")
        except OSError as exc:
            print(f"python -m protocol decode: cannot read {args.file}: {exc.strerror}", file=sys.stderr)
            return 2
    try:
        with stream:
            out = sys.stdout
            for obj in decode_stream(args.kind, stream, args.direction):
                out.write(json.dumps(_clean(obj)) + "\n")
            out.flush()
    except BrokenPipeError:            # `... | head`: the reader left, not an error of ours
        sys.stderr.close()
        return 0
    except OSError as exc:
        print(f"python -m protocol decode: error reading {args.file}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    return 0
