"""One way to declare an interrupt service routine: its source, its prologue cost, its body.

    class AnalogInputs:
        @isr("T2", prologue=C.SMALL_ISR_PROLOGUE)
        def t2_isr(self):
            self.sfr.write("ADCON1", ADCON1_SCAN)
            yield C.T2_START_SCAN + C.SMALL_ISR_EPILOGUE

What every ISR of this firmware begins with, as C30 compiles
`void __attribute__((interrupt)) _T2Interrupt(void) { IFS0bits.T2IF = 0; ... }`, is not written
in the body but added by the declaration, in this order:

    clear_flag(source)                    # IFS0bits.T2IF = 0
    yield prologue + C.CLEAR_FLAG         # the register saves and the BCLR
    yield extra                           # only when FirmwareParams.slow_routine names this source

and then the body. The body's own last yield carries its epilogue (the restores before RETFIE;
the MCU adds RETFIE's 3 cycles and the 4-cycle entry itself).

Why it is compiled, not wrapped: the MCU calls an ISR about 1700 times per virtual second, and a
wrapper (`yield from body()`) would create a second generator at every entry. The decorator
instead takes the body's syntax tree once and compiles a factory whose generator function is
the preamble's statements followed by the body's (line numbers kept, so a traceback points into
the body as written; the body keeps its module's globals). `bind()` runs the factory once per
firmware: the result is the zero-argument generator function the MCU calls, with `self`, the
flag-clear function, the source and the extra cycles as closure variables (`self` copied into
a local at entry, so the body's many `self.` reads cost what a method's do).
"""
from __future__ import annotations

import ast
import inspect
import textwrap

from . import costs as C

_FACTORY = """\
def _make_{name}(_isr_part, _isr_clear_flag, _isr_source, _isr_entry_cycles, _isr_extra_cycles):
    def {name}():
        self = _isr_part
        _isr_clear_flag(_isr_source)
        yield _isr_entry_cycles
        yield _isr_extra_cycles
    return {name}
"""


class Isr:
    """The declaration `@isr(...)` leaves on the class (a class attribute, not a method)."""

    def __init__(self, source: str, prologue: int, body):
        code = body.__code__
        if code.co_argcount != 1 or code.co_varnames[:1] != ("self",):
            raise TypeError(f"@isr({source!r}): {body.__qualname__} must take exactly (self)")
        self.source = source
        self.prologue = prologue
        self.body = body
        self.__doc__ = body.__doc__
        self._factories: dict[bool, object] = {}

    def __repr__(self):
        return f"<ISR {self.source} {self.body.__qualname__}, prologue {self.prologue}>"

    @property
    def entry_cycles(self) -> int:
        """The first cost the ISR yields: its prologue and the BCLR of its flag."""
        return self.prologue + C.CLEAR_FLAG

    def bind(self, part, clear_flag, source, extra_cycles: int = 0):
        """The generator function the MCU runs for this ISR of `part`."""
        with_extra = bool(extra_cycles)
        factory = self._factories.get(with_extra)
        if factory is None:
            factory = self._factories[with_extra] = self._compile(with_extra)
        fn = factory(part, clear_flag, source, self.entry_cycles, extra_cycles)
        fn.__qualname__ = self.body.__qualname__
        return fn

    def _compile(self, with_extra: bool):
        body = self.body
        code = body.__code__
        tree = ast.parse(textwrap.dedent(inspect.getsource(body)))
        ast.increment_lineno(tree, code.co_firstlineno - 1)
        fdef = tree.body[0]
        statements = fdef.body
        if (statements and isinstance(statements[0], ast.Expr)
                and isinstance(statements[0].value, ast.Constant)
                and isinstance(statements[0].value.value, str)):
            statements = statements[1:]               # the docstring
        template = ast.parse(_FACTORY.format(name=fdef.name))
        for node in ast.walk(template):          # the template's lines are the def's line
            if "lineno" in node._attributes:
                node.lineno = node.end_lineno = fdef.lineno
                node.col_offset = node.end_col_offset = 0
        factory = template.body[0]
        generator = factory.body[0]
        # `self = _isr_part` first: the body reads `self` as a local, not through the closure cell
        generator.body[:] = [*generator.body[:4 if with_extra else 3], *statements]
        module = template
        namespace: dict = {}
        exec(compile(module, code.co_filename, "exec"), body.__globals__, namespace)
        made = namespace[factory.name]
        made.__qualname__ = f"{body.__qualname__}.<isr factory>"
        return made


def isr(source: str, *, prologue: int):
    """Declare the decorated `def name(self): ...` the ISR of interrupt source `source` (an
    `mcu.irq` name) whose register saves cost `prologue` cycles (costs.ISR_PROLOGUE or
    costs.SMALL_ISR_PROLOGUE)."""
    def declare(body):
        return Isr(source, prologue, body)
    return declare


def declared_isrs(part) -> list[Isr]:
    """The ISRs declared on `part`'s class, in the order they are written."""
    return [v for v in vars(type(part)).values() if isinstance(v, Isr)]
