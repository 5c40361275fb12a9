"""docs/protocol.md and protocol/ agree: every layout table, every signature, every test vector.

The vectors are checked three ways: our encoder reproduces the hex from the fields, our decoder
gets the fields back from the hex, and an independent reading rebuilds the bytes from the doc's
own tables (struct at the documented offsets and types, the textbook Fletcher-8 loop, pyubx2 for
UBX), so a table and its vector cannot drift apart either.
"""
from __future__ import annotations

import json
import pathlib
import re
import struct

import pytest
from pyubx2 import SET, UBXReader

from protocol import camera, link, log, plantlink, ubx
from protocol.control_record import CONTROL

from .pyubx2_map import MAP, assert_same_fields, pyubx2_fields

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "protocol.md"
TEXT = DOC.read_text()
STRUCT = {"U1": "B", "U2": "H", "U4": "I", "U8": "Q", "I1": "b", "I2": "h", "I4": "i", "I8": "q",
          "X1": "B", "X2": "H", "X4": "I", "R8": "d"}

LAYOUTS = {m.name: m.layout for m in ubx.UBX_MESSAGES if m.layout.fields}
LAYOUTS.update({t.name: t.layout for t in link.LINK.types + camera.CAMERA.types})
LAYOUTS.update(CONTROL=CONTROL, HELLO=plantlink.HELLO, STEP=plantlink.STEP, TRUTH=plantlink.TRUTH)
SIG_TYPES = {t.name: t for t in link.LINK.types + camera.CAMERA.types}


def doc_tables() -> dict[str, list[list[str]]]:
    """'#### NAME' headings followed by an 'offset | field | type' table -> its rows."""
    tables = {}
    # the heading, any prose lines (not headings), then the table
    pattern = r"^#### (\S+)[^\n]*\n(?:[^#|\n][^\n]*\n|\n)*(\| offset \| field \| type \|[^\n]*\n(?:\|[^\n]*\n)+)"
    for m in re.finditer(pattern, TEXT, flags=re.M):
        lines = m.group(2).strip().splitlines()
        rows = [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines[2:]]
        tables[m.group(1)] = rows
    return tables


def doc_vectors() -> list[dict]:
    out = []
    for block in re.findall(r"```vector\n(.*?)```", TEXT, flags=re.S):
        v: dict = {}
        hex_lines = []
        for line in block.splitlines():
            if line.startswith("family: "):
                v["family"] = line[8:].strip()
            elif line.startswith("name: "):
                v["name"] = line[6:].strip()
            elif line.startswith("fields: "):
                v["fields"] = json.loads(line[8:])
            elif line.startswith("hex: ") or (line.startswith("     ") and hex_lines):
                hex_lines.append(line[5:])
        v["raw"] = bytes.fromhex(" ".join(hex_lines))
        out.append(v)
    return out


TABLES = doc_tables()
VECTORS = doc_vectors()


def textbook_fletcher(data: bytes) -> bytes:
    a = b = 0
    for x in data:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return bytes((a, b))


def build_from_table(name: str, fields: dict) -> bytes:
    """A payload packed straight from the doc's table: offset, type, field name."""
    rows = TABLES[name]
    size = 0
    for offset, fname, ftype, *_ in rows:
        base, count = (ftype[:2], int(ftype[3:-1])) if "[" in ftype else (ftype, 1)
        size = max(size, int(offset) + struct.calcsize("<" + STRUCT[base]) * count)
    buf = bytearray(size)
    for offset, fname, ftype, *_ in rows:
        base, count = (ftype[:2], int(ftype[3:-1])) if "[" in ftype else (ftype, 1)
        value = fields.get(fname.strip("`"), 0)
        values = value if count > 1 else [value]
        struct.pack_into(f"<{count}{STRUCT[base]}", buf, int(offset), *values)
    return bytes(buf)


# -- tables ----------------------------------------------------------------------------------
def test_every_layout_in_the_code_has_a_table_in_the_doc():
    assert sorted(LAYOUTS) == sorted(n for n in TABLES if n in LAYOUTS)
    assert set(TABLES) <= set(LAYOUTS), set(TABLES) - set(LAYOUTS)


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_doc_table_matches_the_layout(name):
    layout = LAYOUTS[name]
    rows = TABLES[name]
    assert [r[1].strip("`") for r in rows] == list(layout.names)
    offset = 0
    for row, f in zip(rows, layout.fields):
        doc_offset, _, doc_type, doc_scale_unit, doc_range, _ = row
        assert int(doc_offset) == offset, (name, f.name)
        assert doc_type == f.type + (f"[{f.count}]" if f.count > 1 else ""), (name, f.name)
        expected_range = f.describe_range() if (f.lo is not None or f.hi is not None) else \
            ("any" if f.is_float else "all")
        assert doc_range == expected_range, (name, f.name)
        if f.scale != 1:
            assert doc_scale_unit.startswith(f"{f.scale:g}"), (name, f.name)
        offset += f.size
    assert offset == layout.size


def test_signature_table_matches_the_code():
    rows = re.findall(r"^\| `([0-9A-F]{2})` '.' \| (\w+) \| (\d+) \|", TEXT, flags=re.M)
    assert {name: (int(sig, 16), int(size)) for sig, name, size in rows} == {
        t.name: (t.signature, t.layout.size) for t in SIG_TYPES.values()}


# -- vectors ---------------------------------------------------------------------------------
def test_the_first_vector_is_the_u_blox_specification_example():
    v = VECTORS[0]
    assert (v["family"], v["name"]) == ("ubx", "CFG-MSG-RATE")
    assert v["raw"] == bytes.fromhex("B5 62 06 01 03 00 F0 01 00 FB 11")


def test_every_message_has_a_vector():
    names = {(v["family"], v["name"]) for v in VECTORS}
    for m in ubx.UBX_MESSAGES:
        if not m.name.endswith("-POLL") or m.name in ("CFG-PRT-POLL", "CFG-MSG-POLL"):
            assert ("ubx", m.name) in names, m.name
    for t in link.LINK.types:
        assert ("link", t.name) in names
    assert ("camera", "TRACK") in names
    for n in ("HELLO", "STEP", "TRUTH", "ERROR"):
        assert ("plant", n) in names
    assert {("log", n) for n in ("FILE_HEADER", "NOTE", "CONTROL")} <= names


def _ids(v):
    return f"{v['family']}:{v['name']}"


@pytest.mark.parametrize("v", [v for v in VECTORS if v["family"] == "ubx"], ids=_ids)
def test_ubx_vector(v):
    assert ubx.encode(v["name"], v["fields"]) == v["raw"]
    out = ubx.decode(v["raw"])
    assert (out.name, out.fields) == (v["name"], v["fields"])
    # Independently: pyubx2 accepts the frame, checksum validated, with the vector's values.
    if v["name"] == "CFG-MSG-RATE":
        # pyubx2 1.4 knows only the 8-byte CFG-MSG: the rate lands on DDC (section 4's note).
        parsed = UBXReader.parse(v["raw"], msgmode=SET, validate=1, parsebitfield=0)
        f = v["fields"]
        assert parsed.identity == "CFG-MSG"
        assert pyubx2_fields(parsed) == {"msgClass": f["msgClass"], "msgID": f["msgID"],
                                         "rateDDC": f["rate"], "rateUART1": 0, "rateUART2": 0,
                                         "rateUSB": 0, "rateSPI": 0, "reserved": 0}
        return
    entry = MAP[v["name"]]
    parsed = UBXReader.parse(v["raw"], msgmode=entry.mode, validate=1, parsebitfield=0)
    assert parsed.identity == entry.identity
    assert_same_fields(v["name"], v["fields"], parsed)


@pytest.mark.parametrize("v", [v for v in VECTORS if v["family"] in ("link", "camera")], ids=_ids)
def test_link_and_camera_vector(v):
    table = camera.CAMERA if v["family"] == "camera" else link.LINK
    assert table.encode(v["name"], v["fields"]) == v["raw"]
    assert table.decode(v["raw"]).fields == v["fields"]
    # Independently, from the doc's tables: A5, SIG1, payload by struct, Fletcher-8, 0A.
    sig1 = SIG_TYPES[v["name"]].signature
    head = bytes((0xA5, sig1)) + build_from_table(v["name"], v["fields"])
    assert head + textbook_fletcher(head) + b"\x0a" == v["raw"]


def _lists_to_tuples(fields: dict) -> dict:
    return {k: tuple(x) if isinstance(x, list) else x for k, x in fields.items()}


@pytest.mark.parametrize("v", [v for v in VECTORS if v["family"] == "plant"], ids=_ids)
def test_plant_vector(v):
    fields = _lists_to_tuples(v["fields"])
    assert plantlink.encode(v["name"], fields) == v["raw"]
    assert plantlink.decode(v["raw"]).fields == fields
    if v["name"] != "ERROR":
        payload = build_from_table(v["name"], fields)
        code = {"HELLO": 0x48, "STEP": 0x53, "TRUTH": 0x54}[v["name"]]
        head = struct.pack("<BBH", 0xA7, code, len(payload)) + payload
        assert head + struct.pack("<I", log.crc32(head)) == v["raw"]


@pytest.mark.parametrize("v", [v for v in VECTORS if v["family"] == "log"], ids=_ids)
def test_log_vector(v):
    if v["name"] == "FILE_HEADER":
        assert v["raw"] == log.FILE_HEADER == b"ASHLOG\x01\x00"
        return
    (rec,) = log.LogParser().feed(log.FILE_HEADER + v["raw"])
    f = v["fields"]
    assert (rec.stream_id, rec.t_us) == (f["stream_id"], f["t_us"])
    if v["name"] == "NOTE":
        assert rec.data.decode() == f["data"]
    elif v["name"] == "CONTROL":
        assert log.decode_record(rec) == f["data"]
        assert rec.data == build_from_table("CONTROL", f["data"])
    else:
        assert rec.data == bytes.fromhex(f["data"])
    # Independently: the documented header and CRC-32 (zlib's, per the doc).
    import zlib
    head = struct.pack("<2sHBQ", b"\xe7\x4c", len(rec.data), f["stream_id"], f["t_us"]) + rec.data
    assert head + struct.pack("<I", zlib.crc32(head)) == v["raw"]


def test_crc32_is_the_documented_one():
    assert log.crc32(b"123456789") == 0xCBF43926


def test_a_range_stated_in_a_fields_meaning_is_its_valid_range_or_said_to_be_nominal():
    # The valid-range column is what receivers enforce; a range in the prose that is not
    # enforced must say so, or a reader would expect out-of-range packets to be dropped.
    for name, rows in TABLES.items():
        for _, fname, _, _, valid_range, meaning in rows:
            for lo, hi in re.findall(r"(-?\d+) ?\.\. ?(-?\d+)", meaning):
                assert f"{lo}..{hi}" == valid_range or "nominally" in meaning, (name, fname, meaning)


def test_section_4_records_the_ubx_throughput_ratio_against_pyubx2_with_its_command():
    section_4 = TEXT.split("\n## 4. UBX", 1)[1].split("\n## 5.", 1)[0]
    throughput = section_4.split("### UBX parse throughput", 1)[1]
    assert "`.venv/bin/python benchmarks/bench_ubx_parse.py" in throughput
    ratio = re.search(r"ratio ours/pyubx2  :\s+([\d.]+) x", throughput)
    assert ratio and float(ratio[1]) > 1, "the printed ratio line, as the benchmark prints it"
    assert "cores shared" in throughput                  # the machine note
