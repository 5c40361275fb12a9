"""Specialise a closure for its parameter set: the calls to the Python functions it closes over are
inlined and the numbers it closes over become constants, so the functions the plant runs every
step make no calls to our code and look nothing up.

    fast = specialise(derivative)      # same signature, the same results to the bit

The arithmetic stays the source's: every expression keeps its operations, its operands and their
order, and Python floats have no fused multiply-add, so the same expression tree gives the same
bits. What goes:
- the calls, their argument tuples and their returned tuples: a callee's locals are renamed
  `<callee>_<name>`, its parameters replaced by the caller's names or constants or, when used
  once, by the argument's expression (pure arithmetic: where it is evaluated does not change its
  value); an early `return` becomes an if/else;
- closure look-ups: a number becomes a constant, so CPython's compiler folds the subexpressions
  whose operands are all constants, computing each once with the operation it would do at run
  time: `m * zg * p * r` is ((m * zg) * p) * r and m * zg is folded; `p * m * zg` would stay three
  products. Nothing is regrouped to make a constant;
- the branches on a constant (a model switch, `aux is not None` with aux = None): only the side
  taken is kept.

The functions it takes are plain Python and run as they are too (the reference). Only what the
dynamics use is supported, anything else is refused with SpecialiseError: assignments to names and
tuples of names, augmented assignments, if/else, return, expressions without side effects, item
stores into a parameter (the derivative's `aux`), calls to builtins and math functions, and a call
to an inlinable function only as the whole right-hand side of an assignment. Callees are inlined
one call site after another (no recursion), so a callee's renamed locals are reused by its next
call site. A specialised function is cached by its source and constants: a second Plant with the
same parameters costs no new compilation.
"""
from __future__ import annotations

import ast
import builtins
import inspect
import textwrap
import types

__all__ = ["specialise", "specialised_source", "SpecialiseError"]

_CONSTANT_TYPES = (int, float, bool, str, type(None))
_cache: dict = {}
_CACHE_SIZE = 64        # parameter sets kept compiled (a test suite makes hundreds)


class SpecialiseError(ValueError):
    pass


def specialise(fn: types.FunctionType):
    """`fn` with its callees inlined and its closure's numbers made constants.

    The result has fn's name, parameters and constant defaults; specialised_source(fn) is its
    source."""
    key = _key(fn)
    if key not in _cache:
        if len(_cache) >= _CACHE_SIZE:
            del _cache[next(iter(_cache))]          # the oldest
        _cache[key] = _build(fn)
    return _cache[key]


def _build(fn):
    module, builtins_used = _module(fn)
    code = compile(module, f"<specialised {fn.__qualname__}>", "exec")
    namespace = dict(builtins_used)
    exec(code, namespace)
    out = namespace[fn.__name__]
    out.__doc__ = fn.__doc__
    return out


def _module(fn):
    s = _Specialiser()
    fdef = s.top(fn)
    while True:
        n = sum(1 for _ in ast.walk(fdef))
        fdef.body = _forward(fdef.body)
        _propagate_copies(fdef)
        if sum(1 for _ in ast.walk(fdef)) == n:
            break
    return _locate(ast.Module(body=[fdef], type_ignores=[])), s.globals


def specialised_source(fn) -> str:
    """The Python source of specialise(fn) (for reading it; built anew)."""
    return ast.unparse(_module(fn)[0])


# --- a function's source, parsed once per code object ---
_parsed: dict = {}


class _Source:
    """The parsed def of a code object: its parameters, its locals, the names it reads."""

    def __init__(self, fn):
        tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
        fdef = tree.body[0]
        if not isinstance(fdef, ast.FunctionDef) or fdef.name != fn.__name__:
            raise SpecialiseError(f"{fn.__qualname__}: its source is not a plain def")
        a = fdef.args
        if a.vararg or a.kwarg or a.kwonlyargs or a.posonlyargs or fdef.decorator_list:
            raise SpecialiseError(f"{fn.__qualname__}: only plain positional parameters are supported")
        self.fdef = fdef
        self.params = [p.arg for p in a.args]
        body = [n for st in fdef.body for n in ast.walk(st)]        # not the annotations
        self.locals = {n.id for n in body if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
        self.free = sorted({n.id for n in body if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
                           - set(self.params) - self.locals)


def _source(fn) -> _Source:
    code = fn.__code__
    if code not in _parsed:
        _parsed[code] = _Source(fn)
    return _parsed[code]


def _resolve(fn, name: str):
    """(kind, value) for a name that fn reads and does not bind: a constant, an inlinable
    function or a builtin."""
    cells = dict(zip(fn.__code__.co_freevars, fn.__closure__ or ()))
    if name in cells:
        value = cells[name].cell_contents
    elif name in fn.__globals__:
        value = fn.__globals__[name]
    elif hasattr(builtins, name):
        value = getattr(builtins, name)
    else:
        raise SpecialiseError(f"{fn.__qualname__}: {name} is not defined")
    if type(value) in _CONSTANT_TYPES:
        return "constant", value
    if isinstance(value, types.FunctionType):
        return "inline", value
    if isinstance(value, types.BuiltinFunctionType):
        return "builtin", value
    raise SpecialiseError(f"{fn.__qualname__}: {name} = {value!r} ({type(value).__name__}) "
                          f"is neither a number, a string, a function nor a builtin")


def _key(fn):
    """What the specialised function depends on: the code, and recursively every value it reads
    (a float by its repr, so 0.0 and -0.0 differ; a type with each value, so 1, 1.0, True do)."""
    if not isinstance(fn, types.FunctionType):
        raise SpecialiseError(f"{fn!r}: not a Python function")
    src = _source(fn)
    parts = []
    for name in src.free:
        kind, value = _resolve(fn, name)
        if kind == "inline":
            parts.append((name, _key(value)))
        elif kind == "builtin":
            parts.append((name, id(value)))
        else:
            parts.append((name, type(value), repr(value)))
    defaults = tuple((type(d), repr(d)) for d in fn.__defaults__ or ())
    return fn.__code__, tuple(parts), defaults


class _Template:
    """A callee's body with its constants in, its own callees inlined and its locals renamed;
    its parameters appear as `<prefix><param>` names for each call site to replace, and each
    path ends with a return (early returns made if/else)."""

    def __init__(self, prefix, params, defaults, body, loads, stored):
        self.prefix, self.params, self.defaults, self.body = prefix, params, defaults, body
        self.loads, self.stored = loads, stored        # how often each name is read; those assigned


class _Specialiser:
    def __init__(self):
        self.globals: dict[str, object] = {}      # builtins the generated code calls
        self.prefixes: dict[types.FunctionType, str] = {}
        self.templates: dict[types.FunctionType, _Template] = {}
        self.renamed: dict[str, tuple] = {}        # new name -> (function, its own name)

    def top(self, fn) -> ast.FunctionDef:
        src = _source(fn)
        names = {n: n for n in src.params + sorted(src.locals)}
        body = self.block(fn, src.fdef.body, names, callee=False)
        for n in names:
            self.claim(n, fn, n)
        clash = set(self.globals) & set(self.renamed)
        if clash:
            raise SpecialiseError(f"{fn.__qualname__}: {sorted(clash)} name both a local and a builtin")
        defaults = fn.__defaults__ or ()
        for d in defaults:
            if type(d) not in _CONSTANT_TYPES:
                raise SpecialiseError(f"{fn.__qualname__}: default {d!r} is not a constant")
        args = ast.arguments(posonlyargs=[], args=[ast.arg(p) for p in src.params], vararg=None,
                             kwonlyargs=[], kw_defaults=[], kwarg=None,
                             defaults=[ast.Constant(d) for d in defaults])
        return ast.FunctionDef(fn.__name__, args, body or [ast.Pass()], [], None)

    def claim(self, new: str, fn, original: str) -> None:
        if self.renamed.setdefault(new, (fn, original)) != (fn, original):
            raise SpecialiseError(f"{fn.__qualname__}: {original} renamed {new} clashes with "
                                  f"{self.renamed[new][1]} of {self.renamed[new][0].__qualname__}")

    def template(self, fn) -> _Template:
        if fn not in self.templates:
            src = _source(fn)
            base, i = fn.__name__, 2
            prefix = f"{base}_"
            while prefix in self.prefixes.values():
                prefix, i = f"{base}{i}_", i + 1
            self.prefixes[fn] = prefix
            names = {n: prefix + n for n in src.params + sorted(src.locals)}
            for n, new in names.items():
                self.claim(new, fn, n)
            body = self.block(fn, src.fdef.body, names, callee=True)
            loads: dict[str, int] = {}
            stored = set()
            for st in body:
                for n in ast.walk(st):
                    if isinstance(n, ast.Name):
                        if isinstance(n.ctx, ast.Load):
                            loads[n.id] = loads.get(n.id, 0) + 1
                        else:
                            stored.add(n.id)
            defaults = fn.__defaults__ or ()
            self.templates[fn] = _Template(prefix, src.params,
                                           dict(zip(src.params[len(src.params) - len(defaults):], defaults)),
                                           body, loads, stored)
        return self.templates[fn]

    # --- statements ---
    def block(self, fn, stmts, names, callee, tail=True):
        """stmts with names renamed, constants in, callees inlined, constant branches chosen. In
        a callee an early return takes the rest of the block into both arms of its if, so that
        every path ends with its return; `tail`: the end of stmts is the end of the function."""
        out = []
        for i, st in enumerate(stmts):
            where = f"{fn.__qualname__}, line {getattr(st, 'lineno', '?')}"
            if isinstance(st, ast.Return):
                if st.value is None:
                    raise SpecialiseError(f"{where}: a bare return")
                out.append(ast.Return(self.expr(fn, st.value, names)))
                return out                              # anything after it is unreachable
            if isinstance(st, ast.If):
                test = self.expr(fn, st.test, names)
                returns = callee and any(isinstance(n, ast.Return) for n in ast.walk(st))
                body, orelse = list(st.body), list(st.orelse)
                if returns:
                    rest = list(stmts[i + 1:])
                    body, orelse = body + rest, orelse + rest
                arm_tail = tail if returns else False
                if isinstance(test, ast.Constant):
                    out += self.block(fn, body if test.value else orelse, names, callee, arm_tail)
                else:
                    out.append(ast.If(test, self.block(fn, body, names, callee, arm_tail) or [ast.Pass()],
                                      self.block(fn, orelse, names, callee, arm_tail)))
                if returns:
                    return out
                continue
            if isinstance(st, ast.Assign):
                if len(st.targets) != 1:
                    raise SpecialiseError(f"{where}: chained assignment")
                target = self.target(fn, st.targets[0], names)
                v = st.value
                if isinstance(v, ast.Call) and isinstance(v.func, ast.Name) and v.func.id not in names \
                        and _resolve(fn, v.func.id)[0] == "inline":
                    out += self.inline(fn, v, names, target)
                else:
                    out += _assign(target, self.expr(fn, v, names))
                continue
            if isinstance(st, ast.AugAssign):
                out.append(ast.AugAssign(self.target(fn, st.target, names), st.op, self.expr(fn, st.value, names)))
                continue
            if isinstance(st, ast.Expr) and isinstance(st.value, ast.Constant):
                continue                                # a docstring
            if isinstance(st, ast.Pass):
                continue
            raise SpecialiseError(f"{where}: {type(st).__name__} is not supported")
        if callee and tail:
            raise SpecialiseError(f"{fn.__qualname__}: a path ends without a return")
        return out

    def target(self, fn, node, names):
        if isinstance(node, ast.Name):
            return ast.Name(names[node.id], ast.Store())
        if isinstance(node, ast.Tuple) and all(isinstance(e, ast.Name) for e in node.elts):
            return ast.Tuple([ast.Name(names[e.id], ast.Store()) for e in node.elts], ast.Store())
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) and \
                node.value.id in _source(fn).params:
            return ast.Subscript(self.expr(fn, node.value, names), self.expr(fn, node.slice, names), ast.Store())
        raise SpecialiseError(f"{fn.__qualname__}: cannot assign to {ast.unparse(node)}")

    def expr(self, fn, node, names):
        """A copy of the expression with names renamed and free names resolved."""
        if isinstance(node, ast.Name):
            if not isinstance(node.ctx, ast.Load):
                raise SpecialiseError(f"{fn.__qualname__}: {node.id} stored inside an expression")
            if node.id in names:
                return ast.Name(names[node.id], ast.Load())
            kind, value = _resolve(fn, node.id)
            if kind == "constant":
                return ast.Constant(value)
            if kind == "builtin":
                if self.globals.setdefault(node.id, value) is not value:
                    raise SpecialiseError(f"{fn.__qualname__}: {node.id} names two builtins")
                return ast.Name(node.id, ast.Load())
            raise SpecialiseError(f"{fn.__qualname__}: {node.id}() can be inlined only as the whole "
                                  f"right-hand side of an assignment")
        if isinstance(node, ast.Call):
            f = node.func
            if not (isinstance(f, ast.Name) and f.id not in names and _resolve(fn, f.id)[0] == "builtin"):
                raise SpecialiseError(f"{fn.__qualname__}: a call to {ast.unparse(node.func)} inside an "
                                      f"expression (only builtins may be called there)")
            if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
                raise SpecialiseError(f"{fn.__qualname__}: keywords or * in a call to {node.func.id}")
        if not isinstance(node, _EXPRESSIONS):
            raise SpecialiseError(f"{fn.__qualname__}: {type(node).__name__} is not supported in an expression")
        return _fold(_map_children(node, lambda c: self.expr(fn, c, names)))

    # --- inlining ---
    def inline(self, caller, call: ast.Call, names, targets):
        callee = _resolve(caller, call.func.id)[1]
        t = self.template(callee)
        where = f"{caller.__qualname__}: {callee.__name__}()"
        if any(isinstance(a, ast.Starred) for a in call.args) or len(call.args) > len(t.params):
            raise SpecialiseError(f"{where}: *args or too many arguments")
        bound = dict(zip(t.params, (self.expr(caller, a, names) for a in call.args)))
        for kw in call.keywords:
            if kw.arg is None or kw.arg not in t.params or kw.arg in bound:
                raise SpecialiseError(f"{where}: bad keyword argument")
            bound[kw.arg] = self.expr(caller, kw.value, names)
        out, subst = [], {}
        for p in t.params:
            marker = t.prefix + p
            if p in bound:
                arg = bound[p]
            elif p in t.defaults and type(t.defaults[p]) in _CONSTANT_TYPES:
                arg = ast.Constant(t.defaults[p])
            else:
                raise SpecialiseError(f"{where}: needs {p}")
            if marker not in t.stored and (isinstance(arg, (ast.Name, ast.Constant)) or t.loads.get(marker, 0) <= 1):
                subst[marker] = arg                     # read where it is used
            else:
                out += _assign(ast.Name(marker, ast.Store()), arg)
        return out + _instantiate(t.body, subst, targets)


_EXPRESSIONS = (ast.BinOp, ast.UnaryOp, ast.BoolOp, ast.Compare, ast.IfExp, ast.Call, ast.Constant,
                ast.Tuple, ast.Name, ast.Subscript)


def _map_children(node, f):
    """A shallow copy of node with f applied to each child node (lists element by element)."""
    fields = {}
    for name in node._fields:
        v = getattr(node, name, None)
        if isinstance(v, ast.AST) and not isinstance(v, (ast.expr_context, ast.operator, ast.unaryop,
                                                         ast.boolop, ast.cmpop)):
            fields[name] = f(v)
        elif isinstance(v, list):
            fields[name] = [f(x) if isinstance(x, ast.AST) and not isinstance(x, ast.cmpop) else x for x in v]
        else:
            fields[name] = v
    return type(node)(**fields)


def _fold(node):
    """Decide what a constant decides, as Python would at run time: `not C`, a leading constant
    in and/or, a comparison of two constants, `a if C else b`. Arithmetic is left to the compiler."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not) and isinstance(node.operand, ast.Constant):
        return ast.Constant(not node.operand.value)
    if isinstance(node, ast.BoolOp):
        values = list(node.values)
        while len(values) > 1 and isinstance(values[0], ast.Constant):
            c = values[0].value
            if (isinstance(node.op, ast.Or) and c) or (isinstance(node.op, ast.And) and not c):
                return values[0]
            values.pop(0)
        return values[0] if len(values) == 1 else ast.BoolOp(node.op, values)
    if isinstance(node, ast.Compare) and len(node.ops) == 1 and isinstance(node.left, ast.Constant) \
            and isinstance(node.comparators[0], ast.Constant):
        a, b, op = node.left.value, node.comparators[0].value, type(node.ops[0])
        ops = {ast.Is: lambda: a is b, ast.IsNot: lambda: a is not b, ast.Eq: lambda: a == b,
               ast.NotEq: lambda: a != b}
        if op in ops:
            return ast.Constant(ops[op]())
    if isinstance(node, ast.IfExp) and isinstance(node.test, ast.Constant):
        return node.body if node.test.value else node.orelse
    return node


def _instantiate(body, subst, targets):
    """A call site's copy of a template body: markers replaced, constant branches chosen again
    (an argument may be a constant), each return an assignment to the call's targets."""
    def expr(node):
        if isinstance(node, ast.Name):
            if isinstance(node.ctx, ast.Load) and node.id in subst:
                return subst[node.id]
            return ast.Name(node.id, node.ctx)
        return _fold(_map_children(node, expr))

    out = []
    for st in body:
        if isinstance(st, ast.Return):
            out += _assign(targets, expr(st.value))
        elif isinstance(st, ast.If):
            test = expr(st.test)
            if isinstance(test, ast.Constant):
                out += _instantiate(st.body if test.value else st.orelse, subst, targets)
            else:
                out.append(ast.If(test, _instantiate(st.body, subst, targets) or [ast.Pass()],
                                  _instantiate(st.orelse, subst, targets)))
        elif isinstance(st, ast.Assign):
            out += _assign(expr(st.targets[0]), expr(st.value))
        elif isinstance(st, ast.AugAssign):
            out.append(ast.AugAssign(expr(st.target), st.op, expr(st.value)))
        else:
            raise SpecialiseError(f"{type(st).__name__} in a template")
    return out


def _names_read_always(node) -> set[str]:
    if isinstance(node, ast.IfExp):
        return _names_read_always(node.test)
    if isinstance(node, ast.BoolOp):
        return _names_read_always(node.values[0])
    if isinstance(node, ast.Name):
        return {node.id} if isinstance(node.ctx, ast.Load) else set()
    out = set()
    for child in ast.iter_child_nodes(node):
        out |= _names_read_always(child)
    return out


def _names_read(node) -> set[str]:
    return {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}


def _assign(target, value) -> list[ast.stmt]:
    """target = value; a tuple of names given a tuple of as many values becomes one assignment
    each (no tuple built and unpacked) when no value reads a name being assigned."""
    if isinstance(target, ast.Tuple) and isinstance(value, ast.Tuple) and \
            len(target.elts) == len(value.elts):
        names = [t.id for t in target.elts]
        if len(set(names)) == len(names) and not (set(names) & _names_read(value)):
            return [ast.Assign([ast.Name(t, ast.Store())], v) for t, v in zip(names, value.elts)]
    return [ast.Assign([target], value)]


def _locate(tree):
    """Give every node of the generated tree a line 1 (compile wants one); the quick form of
    ast.fix_missing_locations, for a tree made of new nodes."""
    stack = [tree]
    while stack:
        n = stack.pop()
        if "lineno" in n._attributes:
            n.lineno = n.end_lineno = 1
            n.col_offset = n.end_col_offset = 0
        for name in n._fields:
            v = getattr(n, name, None)
            if isinstance(v, list):
                stack.extend(x for x in v if isinstance(x, ast.AST))
            elif isinstance(v, ast.AST):
                stack.append(v)
    return tree


# --- copies ---
def _propagate_copies(fdef) -> None:
    """Drop each `x = y` (y a name) where x is assigned nowhere else and y is a parameter never
    assigned or a name assigned once: y then holds the same value wherever x is read (the one
    store of y comes before the copy, which reads it), so the reads of x read y. A copy is no
    operation on a float: the values are the same objects."""
    params = {a.arg for a in fdef.args.args}
    stores: dict[str, int] = {}
    for n in ast.walk(fdef):
        if isinstance(n, ast.Name) and not isinstance(n.ctx, ast.Load):
            stores[n.id] = stores.get(n.id, 0) + 1
    copies = {}
    for n in ast.walk(fdef):
        if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name) and isinstance(n.value, ast.Name):
            x, y = n.targets[0].id, n.value.id
            if x != y and x not in params and stores.get(x) == 1 and \
                    (stores.get(y, 0) == (0 if y in params else 1)):
                copies[x] = y
    if not copies:
        return

    def root(x):
        while x in copies:
            x = copies[x]
        return x

    for n in ast.walk(fdef):
        if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load) and n.id in copies:
            n.id = root(n.id)

    def prune(stmts):
        out = []
        for st in stmts:
            if isinstance(st, ast.Assign) and isinstance(st.targets[0], ast.Name) and st.targets[0].id in copies:
                continue
            if isinstance(st, ast.If):
                st.body = prune(st.body) or [ast.Pass()]
                st.orelse = prune(st.orelse)
            out.append(st)
        return out

    fdef.body = prune(fdef.body)


# --- single-use temporaries ---
def _forward(stmts, live_out=frozenset()):
    """Put each value assigned to a name and then read once, in the head of a later statement of
    the same block (an assignment's value, an if's test, a return), into that one expression,
    when nothing in between assigns its operands and the name is not read again (liveness): the
    same operations on the same operands, evaluated where they are used; one store and one load
    fewer. A chain of such temporaries becomes one expression, as in the source before it was
    split into terms."""
    n = len(stmts)
    live_after = [frozenset()] * n
    live = set(live_out)
    for k in range(n - 1, -1, -1):
        live_after[k] = frozenset(live)
        live = _live_before(stmts[k], live)
    for k, st in enumerate(stmts):
        if isinstance(st, ast.If):
            st.body = _forward(st.body, live_after[k]) or [ast.Pass()]
            st.orelse = _forward(st.orelse, live_after[k])
    info = [_Stats(st) for st in stmts]
    dead = [False] * n
    for i, st in enumerate(stmts):
        if not (isinstance(st, ast.Assign) and isinstance(st.targets[0], ast.Name)):
            continue
        x = st.targets[0].id
        operands = info[i].reads.keys() | {x}
        safe = _cannot_raise(st.value)     # else it may move only where it is always evaluated,
        for j in range(i + 1, n):          # past nothing else that may raise (the same exception first)
            if dead[j]:
                continue
            c = info[j].reads.get(x, 0)
            if c:
                if c == 1 and x not in live_after[j] and \
                        (x in info[j].head_always and not info[j].raises if not safe else x in info[j].head) \
                        and _replace(stmts[j], x, st.value):
                    dead[i] = True
                    info[j] = _Stats(stmts[j])
                break
            if info[j].writes & operands or (not safe and info[j].raises):
                break
    for i, st in enumerate(stmts):              # and what nobody reads goes, if it cannot raise
        if not dead[i] and isinstance(st, ast.Assign) and isinstance(st.targets[0], ast.Name) \
                and st.targets[0].id not in live_after[i] and _cannot_raise(st.value):
            dead[i] = True
    return [st for st, d in zip(stmts, dead) if not d]


def _cannot_raise(node) -> bool:
    return not any(isinstance(n, (ast.Call, ast.Subscript)) or
                   (isinstance(n, ast.BinOp) and isinstance(n.op, (ast.Div, ast.FloorDiv, ast.Mod, ast.Pow)))
                   for n in ast.walk(node))


class _Stats:
    """What a statement reads (with counts; an augmented assignment reads its target too), what
    it reads in its head (evaluated first and always) and what it assigns, nested blocks included."""

    def __init__(self, st):
        self.reads: dict[str, int] = {}
        self.writes: set[str] = set()
        for n in ast.walk(st):
            if isinstance(n, ast.Name):
                if isinstance(n.ctx, ast.Load):
                    self.reads[n.id] = self.reads.get(n.id, 0) + 1
                else:
                    self.writes.add(n.id)
        if isinstance(st, ast.AugAssign) and isinstance(st.target, ast.Name):
            self.reads[st.target.id] = self.reads.get(st.target.id, 0) + 1
        heads = _heads(st)
        self.head = set().union(*(_names_read(h) for h in heads))
        # read whatever the values (not in the arms of an `a if c else b` or after an and/or's first)
        self.head_always = set().union(*(_names_read_always(h) for h in heads))
        self.raises = not _cannot_raise(st)


def _heads(st) -> list:
    if isinstance(st, ast.If):
        return [st.test]
    if isinstance(st, ast.Assign):
        t = st.targets[0]
        return [st.value] + ([t.value, t.slice] if isinstance(t, ast.Subscript) else [])
    if isinstance(st, (ast.AugAssign, ast.Return)):
        return [st.value]
    return []


def _live_before(st, live: set) -> set:
    """The names live before st, given those live after it."""
    if isinstance(st, ast.Return):
        return set(_names_read(st.value))
    if isinstance(st, ast.If):
        after_body = set(live)
        for s in reversed(st.body):
            after_body = _live_before(s, after_body)
        after_orelse = set(live)
        for s in reversed(st.orelse):
            after_orelse = _live_before(s, after_orelse)
        return _names_read(st.test) | after_body | after_orelse
    if isinstance(st, ast.Assign) and not isinstance(st.targets[0], ast.Subscript):
        t = st.targets[0]
        written = {t.id} if isinstance(t, ast.Name) else {e.id for e in t.elts}
        return (live - written) | _names_read(st.value)
    out = set(live) | set(_Stats(st).reads)              # augmented assignments, item stores
    return out


def _replace(st, name: str, value) -> bool:
    """Put value where `name` is read in the head of st (one place)."""
    for h in _heads(st):
        if isinstance(h, ast.Name) and h.id == name:
            for field in ("test", "value"):
                if getattr(st, field, None) is h:
                    setattr(st, field, value)
                    return True
        for node in ast.walk(h):
            for field in node._fields:
                v = getattr(node, field, None)
                if isinstance(v, ast.Name) and v.id == name and isinstance(v.ctx, ast.Load):
                    setattr(node, field, value)
                    return True
                if isinstance(v, list):
                    for k, x in enumerate(v):
                        if isinstance(x, ast.Name) and x.id == name and isinstance(x.ctx, ast.Load):
                            v[k] = value
                            return True
    return False
