"""Testing the firmware's timing from the outside: a run as data, a query API over the MCU's
event trace, assertions that say what moved, golden traces, and the pytest plugin
(`airship_rig` fixture, plugin.py; docs/testing.md).

    from firmware_emu.testing import Trace, fly, assert_period, assert_latency
"""
from .assertions import (assert_bytes, assert_delay, assert_latency, assert_no_missed, assert_no_overrun,
                         assert_period, assert_service, assert_within)
from .golden import assert_matches_golden, first_difference, golden_lines
from .irq_timing import IrqTiming, percentile
from .rig_run import RigRun, TapCapture, fly
from .serial_lines import ReceivedBytes, SerialLine
from .trace_query import PERIPHERAL_SOURCES, Trace, TraceQueryError
from .waveforms import EventSeries, FlagSeries, Intervals, Peripheral, PinWaveform

__all__ = ["Trace", "TraceQueryError", "IrqTiming", "SerialLine", "ReceivedBytes", "PinWaveform",
           "EventSeries", "FlagSeries", "Peripheral", "Intervals", "PERIPHERAL_SOURCES", "percentile",
           "fly", "RigRun", "TapCapture",
           "assert_period", "assert_latency", "assert_service", "assert_no_overrun", "assert_no_missed",
           "assert_delay", "assert_bytes", "assert_within",
           "assert_matches_golden", "first_difference", "golden_lines"]
