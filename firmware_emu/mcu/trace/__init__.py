"""Event traces: a compact binary stream (tracer.py), its reader, text rendering for golden files,
a differ, and VCD export (vcd_export.py)."""
from .reader import TraceFormatError, TraceRecord, read_trace, trace_text
from .tracer import KINDS, Tracer

__all__ = ["Tracer", "KINDS", "TraceFormatError", "TraceRecord", "read_trace", "trace_text"]
