"""The firmware's structure: one `@isr` declaration per interrupt source, the preamble it adds
(flag cleared, prologue, the slow-routine option's extra cycles) and nothing else, tracebacks
into the body as written; payloads packed and unpacked by field name; the uplink's dispatch
covering the uplink table."""
import traceback

import pytest
from hypothesis import given
from hypothesis import strategies as st

from firmware_emu.firmware import PRIORITIES, ROUTINES, FirmwareParams, GondolaFirmware
from firmware_emu.firmware import costs as C
from firmware_emu.firmware.isr import declared_isrs, isr
from firmware_emu.firmware.packing import payload_packer, payload_unpacker
from firmware_emu.mcu import MCU
from protocol.link import IMU, UPLINK
from protocol.ubx_messages import BY_NAME as UBX


def test_every_prioritised_source_has_exactly_one_declared_isr_and_every_slowable_routine_exists():
    fw = GondolaFirmware(MCU())
    sources = [d.source for part in fw.parts() for d in declared_isrs(part)]
    assert sorted(sources) == sorted(PRIORITIES)
    assert set(ROUTINES) == set(sources) | {"main"}
    assert set(fw.isrs()) == set(PRIORITIES)


class _Part:
    def __init__(self):
        self.log = []

    @isr("T1", prologue=C.ISR_PROLOGUE)
    def t1_isr(self):
        self.log.append("body")
        yield 7

    @isr("T2", prologue=C.SMALL_ISR_PROLOGUE)
    def t2_isr(self):
        """A docstring is not code."""
        raise RuntimeError("from the body")
        yield 1


RAISE_LINE = next(i for i, line in enumerate(open(__file__), 1) if 'RuntimeError("from the body")' in line)


@pytest.mark.parametrize("extra", [0, 1234])
def test_the_declaration_adds_the_flag_clear_the_prologue_and_the_extra_cycles_before_the_body(extra):
    part = _Part()
    cleared = []
    fn = _Part.t1_isr.bind(part, lambda src: cleared.append(src) or part.log.append("clear"), "SRC",
                           extra)
    gen = fn()
    assert next(gen) == C.ISR_PROLOGUE + C.CLEAR_FLAG and cleared == ["SRC"] and part.log == ["clear"]
    rest = list(gen)
    assert rest == ([extra] if extra else []) + [7]
    assert part.log == ["clear", "body"]
    assert fn.__qualname__ == "_Part.t1_isr"
    assert fn.__code__.co_filename == __file__


def test_an_exception_in_a_body_points_at_its_line_as_written():
    fn = _Part.t2_isr.bind(_Part(), lambda src: None, "SRC")
    gen = fn()
    assert next(gen) == C.SMALL_ISR_PROLOGUE + C.CLEAR_FLAG
    with pytest.raises(RuntimeError) as info:
        next(gen)
    last = traceback.extract_tb(info.value.__traceback__)[-1]
    assert (last.filename, last.lineno) == (__file__, RAISE_LINE)
    assert "from the body" in last.line


def test_an_isr_body_must_take_only_self():
    with pytest.raises(TypeError, match="exactly"):
        isr("T1", prologue=1)(lambda self, x: None)


def test_the_slow_routine_option_reaches_only_the_named_isr():
    # the extra yield is compiled into the slowed ISR only: the others do not even look it up
    fw = GondolaFirmware(MCU(), FirmwareParams(slow_routine="ADC", slow_routine_cycles=500))
    for source, fn in fw.isrs().items():
        names = fn.__code__.co_freevars
        if source == "ADC":
            assert fn.__closure__[names.index("_isr_extra_cycles")].cell_contents == 500
        else:
            assert "_isr_extra_cycles" not in names, source


def test_the_uplink_dispatch_has_a_handler_for_every_uplink_packet_type():
    fw = GondolaFirmware(MCU())
    dispatch = fw.uplink._dispatch_by_signature
    assert sorted(dispatch) == sorted(t.signature for t in UPLINK.types)
    assert sorted(name for name, _, _ in dispatch.values()) == sorted(t.name for t in UPLINK.types)
    assert sorted(fw.uplink.by_name) == sorted(t.name for t in UPLINK.types)


# -- packing by name --------------------------------------------------------------------------------
@given(st.data())
def test_a_payload_packed_by_name_decodes_to_the_same_fields_in_protocol(data):
    values = {}
    for f in IMU.layout.fields:
        lo, hi = f.valid_range()
        values[f.name] = data.draw(st.integers(lo, hi), label=f.name)
    payload = payload_packer(IMU.layout)(**values)
    assert IMU.layout.decode(payload) == values


def test_a_packer_refuses_a_missing_or_unknown_field():
    pack = payload_packer(IMU.layout)
    values = {f.name: 0 for f in IMU.layout.fields}
    with pytest.raises(TypeError, match="seq"):
        pack(**{k: v for k, v in values.items() if k != "seq"})
    with pytest.raises(TypeError, match="sequence"):
        pack(**values, sequence=1)


@given(st.binary(min_size=52, max_size=52), st.sets(st.sampled_from(UBX["NAV-SOL"].layout.names), min_size=1))
def test_an_unpacker_reads_the_named_fields_at_their_layout_offsets(payload, names):
    layout = UBX["NAV-SOL"].layout
    record = payload_unpacker(layout, *sorted(names))(payload)
    full = layout.decode(payload)
    assert record._asdict() == {n: full[n] for n in record._fields} and set(record._fields) == names


def test_an_unpacker_refuses_an_unknown_field():
    with pytest.raises(ValueError, match="no field 'latitude'"):
        payload_unpacker(UBX["NAV-POSLLH"].layout, "latitude")


def test_the_firmware_takes_only_data_from_protocol_never_a_parser_or_its_checksum():
    # issue 14: a framing or checksum mistake in protocol/ must not cancel out end to end
    import ast
    import pathlib
    allowed = {"protocol.link": {"IMU", "GPS", "UPLINK", "RESET_CAUSES", "STATUS_ANEMO_STALL",
                                 "STATUS_COMPASS_OK", "STATUS_GPS_FIX", "STATUS_JUST_RESET", "STATUS_MOTOR_TIMEOUT",
                                 "STATUS_TICK_OVERRUN", "STATUS_UART_OVERRUN"},
               "protocol.layout": {"WIRE_TYPES"}, "protocol.ubx_messages": {"BY_NAME"}}
    folder = pathlib.Path(GondolaFirmware.__module__.replace(".", "/")).parent
    root = pathlib.Path(__file__).resolve().parents[3]
    seen = {}
    for path in sorted((root / folder).glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                assert not any(a.name.startswith("protocol") for a in node.names), path.name
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("protocol"):
                names = {a.name for a in node.names}
                assert node.module in allowed and names <= allowed[node.module], (path.name, node.module, names)
                seen.setdefault(node.module, set()).update(names)
    assert seen["protocol.link"] >= {"UPLINK", "IMU", "GPS"}
