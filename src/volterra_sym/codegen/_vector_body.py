"""SIMD block kernels for the numba backend: a straight-line body over a block of points.

The numba backend compiles every harmonic body (``_c<m>``, ``_c<m>_orders``) on scalars
and calls it once per point: complex scalar arithmetic, at the scalar peak of one core.
This module rewrites the same body, at generation time, into a *block kernel*
``_v<body>(order, inp, sc, res, w)`` that evaluates ``w <= _VW`` points at once in
real arithmetic, so that LLVM vectorises it across the points (SIMD):

* every value is split into real and imaginary parts (real values stay one float64:
  ``Omega**2``, ``1/k`` cost one operation, not a complex one); the operations are the
  numpy ones written out (``a*c - b*d``; ``_inverse`` as one real division; the complex
  quotient by Smith's algorithm, as numpy);
* every maximal run of assignments becomes one loop ``for i in range(w)`` over the
  block, its values scalar locals of the loop body; a value that another run reads is
  stored in the block's scratch ``sc`` (row ``slot``, ``_VW`` points a row), the inputs
  are read from ``inp`` (row per argument) and results written to ``res`` (real and
  imaginary rows per output row);
* the branches on ``order`` (a scalar, the same for every point) stay branches around
  the loops, ``return`` ends the kernel. Variables are renamed to single assignments
  (``_3``), so every name has one type in every branch.

Only the statement forms the body printers emit are accepted (assignments and ``+=``
``-=`` ``*=`` to names; ``+ - * /``, integer powers, ``np.conjugate``, ``_inverse``,
``np.sqrt`` of real values;
``if order < N`` style tests; ``_c = [_zero] * rows`` and ``_c[k] = value`` per-order
lists; returns of a value, a list of values or the per-order list). Any other body is
left to the scalar path (:func:`vector_kernel` returns None), so the rewrite can only
speed a module up, never change what it computes beyond rounding. (One difference in
non-finite arithmetic: a real times a complex value is two real products, where numpy
promotes the real value to complex, so an infinite part can give ``inf`` here where
numpy gives ``nan``; a nan input gives nan as in numpy.)

On the two-tone Duffing module (order 7, line (1, 0), 10**6 points) the kernels take
about half the time of the scalar bodies per core (AVX2/AVX-512 machine, ``_VW = 8``;
4 to 16 within 3 %, 64 is slower: the scratch rows leave L1), for about twice the
compile time (~20 s a body on first call).
"""

from __future__ import annotations

import ast
from typing import NamedTuple

__all__ = ["VectorKernel", "vector_kernel", "vector_kernels"]

#: Name of the block width constant of the generated module (points per kernel call).
WIDTH = "_VW"


class VectorKernel(NamedTuple):
    """The block kernel of one body: its name, source text and scratch rows."""

    body: str
    name: str
    source: str
    slots: int


class _NotVectorisable(Exception):
    """A body form outside the accepted subset (the body stays on the scalar path)."""


def _names(node: ast.AST) -> set[str]:
    return {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}


def _terminates(body: list[ast.stmt]) -> bool:
    """Whether ``body`` always ends in a return."""
    if not body:
        return False
    last = body[-1]
    if isinstance(last, ast.Return):
        return True
    return isinstance(last, ast.If) and _terminates(last.body) and _terminates(last.orelse)


def _order_test(test: ast.expr) -> str:
    ok = (isinstance(test, ast.Compare) and isinstance(test.left, ast.Name) and test.left.id == "order"
          and len(test.ops) == 1 and isinstance(test.ops[0], (ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.Eq))
          and isinstance(test.comparators[0], ast.Constant) and type(test.comparators[0].value) is int)
    if not ok:
        raise _NotVectorisable("a test other than `order <op> int`")
    return ast.unparse(test)


def _is_list_init(value: ast.expr) -> bool:
    return (isinstance(value, ast.BinOp) and isinstance(value.op, ast.Mult) and isinstance(value.left, ast.List)
            and len(value.left.elts) == 1 and isinstance(value.left.elts[0], ast.Name)
            and _names(value.right) <= {"order"})


class _SingleAssignment(ast.NodeTransformer):
    """Rename every assignment to a fresh name and infer its type ("r" or "c")."""

    def __init__(self, inputs: list[str]):
        self.inputs = inputs
        self.types = {a: "r" for a in inputs}
        self.env = {a: a for a in inputs}
        self.lists: set[str] = set()

    def fresh(self, name: str, kind: str) -> str:
        version = f"_{len(self.types) - len(self.inputs)}"  # never an argument name
        self.env[name], self.types[version] = version, kind
        return version

    def visit_Name(self, node: ast.Name) -> ast.Name:
        if node.id not in self.env:
            raise _NotVectorisable(f"the name {node.id}")
        return ast.Name(self.env[node.id], ast.Load())

    def visit_Call(self, node: ast.Call) -> ast.Call:
        return ast.Call(node.func, [self.visit(a) for a in node.args], [])

    def block(self, body: list[ast.stmt]) -> list[ast.stmt]:
        out = []
        for s in body:
            if isinstance(s, ast.Delete) or (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant)):
                continue
            s = self.statement(s)
            if s is not None:
                out.append(s)
        return out

    def statement(self, s: ast.stmt) -> ast.stmt | None:
        """``s`` renamed (None for an alias ``x = y``, which only renames)."""
        if isinstance(s, ast.AugAssign) and isinstance(s.target, ast.Name):
            s = ast.Assign([ast.Name(s.target.id, ast.Store())], ast.BinOp(ast.Name(s.target.id, ast.Load()), s.op, s.value))
        if isinstance(s, ast.Assign) and len(s.targets) == 1:
            return self.assignment(s.targets[0], s.value)
        if isinstance(s, ast.If):
            _order_test(s.test)
            saved = dict(self.env)
            body = self.block(s.body)
            self.env = dict(saved)
            orelse = self.block(s.orelse)
            for branch in (s.body, s.orelse):
                if not _terminates(branch) and any(isinstance(t, ast.Assign) and isinstance(t.targets[0], ast.Name)
                                                   for t in ast.walk(ast.Module(branch, []))):
                    raise _NotVectorisable("a branch that assigns and falls through")
            self.env = saved
            return ast.If(s.test, body, orelse)
        if isinstance(s, ast.Return) and s.value is not None:
            if isinstance(s.value, ast.Name) and s.value.id in self.lists:
                return s
            elts = s.value.elts if isinstance(s.value, ast.List) else [s.value]
            for e in elts:
                self.kind(e)
            return ast.Return(self.visit(s.value))
        raise _NotVectorisable(f"a {type(s).__name__} statement")

    def assignment(self, target: ast.expr, value: ast.expr) -> ast.stmt | None:
        if isinstance(target, ast.Name) and _is_list_init(value):
            self.lists.add(target.id)
            return ast.Assign([target], ast.BinOp(ast.List([self.visit(value.left.elts[0])], ast.Load()),
                                                  ast.Mult(), value.right))
        if isinstance(target, ast.Subscript):
            if not (isinstance(target.value, ast.Name) and target.value.id in self.lists) \
                    or _names(target.slice) - {"order"}:
                raise _NotVectorisable("a subscript target")
            self.kind(value)
            return ast.Assign([target], self.visit(value))
        if not isinstance(target, ast.Name) or target.id in self.inputs or target.id == "order":
            raise _NotVectorisable("a target other than a local name")
        kind = self.kind(value)
        if isinstance(value, ast.Name):
            self.env[target.id] = self.env[value.id]
            return None
        value = self.visit(value)
        return ast.Assign([ast.Name(self.fresh(target.id, kind), ast.Store())], value)

    def kind(self, e: ast.expr) -> str:
        """The type of ``e`` over the current names: "r" (float64) or "c" (complex128)."""
        if isinstance(e, ast.Name):
            if e.id not in self.env:
                raise _NotVectorisable(f"the name {e.id}")
            return self.types[self.env[e.id]]
        if isinstance(e, ast.Constant) and type(e.value) in (int, float, complex):
            return "c" if isinstance(e.value, complex) else "r"
        if isinstance(e, ast.UnaryOp) and isinstance(e.op, (ast.USub, ast.UAdd)):
            return self.kind(e.operand)
        if isinstance(e, ast.BinOp) and isinstance(e.op, ast.Pow):
            if not (isinstance(e.right, ast.Constant) and type(e.right.value) is int and 1 <= e.right.value <= 8):
                raise _NotVectorisable("a power other than a small positive integer")
            return self.kind(e.left)
        if isinstance(e, ast.BinOp) and isinstance(e.op, (ast.Add, ast.Sub, ast.Mult, ast.Div)):
            return "c" if "c" in (self.kind(e.left), self.kind(e.right)) else "r"
        if isinstance(e, ast.Call) and not e.keywords:
            f = ast.unparse(e.func)
            if f == "np.conjugate" and len(e.args) == 1:
                return self.kind(e.args[0])
            if f == "_inverse" and len(e.args) in (2, 3) and all(self.kind(a) == "r" for a in e.args):
                return "c"
            if f == "np.sqrt" and len(e.args) == 1 and self.kind(e.args[0]) == "r":
                return "r"
        raise _NotVectorisable(f"the expression {ast.unparse(e)}")


def _atom(s: str) -> bool:
    if s.isidentifier():
        return True
    try:
        float(s)
    except ValueError:
        return False
    return True


class _Lowering:
    """Real arithmetic for one loop body: expressions to strings, with locals where a part is reused."""

    def __init__(self, types: dict[str, str]):
        self.types = types
        self.lines: list[str] = []
        self.n = 0
        #: names read from memory in the current loop -> their local names
        self.alias: dict[str, str] = {}

    def atom(self, x: str) -> str:
        """``x`` itself if a name or a literal, else a fresh local assigned ``x`` (read more than once)."""
        if _atom(x):
            return x
        self.n += 1
        self.lines.append(f"_t{self.n} = {_bare(x)}")
        return f"_t{self.n}"

    def atoms(self, v: tuple[str, ...]) -> tuple[str, ...]:
        return (v[0], *(self.atom(x) for x in v[1:]))

    def assign(self, targets: tuple[str, ...], e: ast.expr) -> None:
        """``targets = e`` (one name for a real value, real and imaginary names for a complex one)."""
        v = self.expr(e)
        parts = v[1:] if len(targets) == len(v) - 1 else (v[1], "0.0")
        self.lines += [f"{t} = {_bare(x)}" for t, x in zip(targets, parts)]

    def complex(self, e: ast.expr) -> tuple[str, str]:
        v = self.expr(e)
        return (_bare(v[1]), _bare(v[2])) if v[0] == "c" else (_bare(v[1]), "0.0")

    def expr(self, e: ast.expr) -> tuple[str, ...]:
        """``("r", x)`` or ``("c", re, im)``: names, literals or parenthesised expressions."""
        if isinstance(e, ast.Name):
            n = self.alias.get(e.id, e.id)
            return ("c", f"{n}r", f"{n}i") if self.types[e.id] == "c" else ("r", n)
        if isinstance(e, ast.Constant):
            if isinstance(e.value, complex):
                return ("c", repr(e.value.real), repr(e.value.imag))
            return ("r", repr(float(e.value)))
        if isinstance(e, ast.UnaryOp):
            v = self.expr(e.operand)
            return v if isinstance(e.op, ast.UAdd) else (v[0], *(f"(-{x})" for x in v[1:]))
        if isinstance(e, ast.Call):
            return self.call(ast.unparse(e.func), [self.expr(a) for a in e.args])
        a = self.expr(e.left)
        if isinstance(e.op, ast.Pow):
            a = self.atoms(a)
            out = a
            for _ in range(e.right.value - 1):
                out = self.binop(ast.Mult, self.atoms(out), a)
            return out
        return self.binop(type(e.op), a, self.expr(e.right))

    def call(self, f: str, args: list[tuple[str, ...]]) -> tuple[str, ...]:
        if f == "np.sqrt":  # of a real value (nan below 0, as numpy)
            return ("r", f"np.sqrt({_bare(args[0][1])})")
        if f == "np.conjugate":
            return args[0] if args[0][0] == "r" else ("c", args[0][1], f"(-{args[0][2]})")
        re, nim = self.atom(args[0][1]), self.atom(args[1][1])  # _inverse
        r = self.atom(args[2][1] if len(args) == 3 else f"(1.0 / ({re} * {re} + {nim} * {nim}))")
        return ("c", f"({re} * {r})", f"({nim} * {r})")

    def binop(self, op: type, a: tuple[str, ...], b: tuple[str, ...]) -> tuple[str, ...]:
        sym = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/"}[op]
        if a[0] == "r" and b[0] == "r":
            return ("r", f"({a[1]} {sym} {b[1]})")
        if op in (ast.Add, ast.Sub):
            if a[0] == "r":
                return ("c", f"({a[1]} {sym} {b[1]})", b[2] if op is ast.Add else f"(-{b[2]})")
            if b[0] == "r":
                return ("c", f"({a[1]} {sym} {b[1]})", a[2])
            return ("c", f"({a[1]} {sym} {b[1]})", f"({a[2]} {sym} {b[2]})")
        if op is ast.Mult and "r" in (a[0], b[0]):
            (x,), z = (self.atom(a[1]),), b
            if b[0] == "r":
                (x,), z = (self.atom(b[1]),), a
            return ("c", f"({z[1]} * {x})", f"({z[2]} * {x})")
        a, b = self.atoms(a), self.atoms(b)
        if op is ast.Mult:
            return ("c", f"({a[1]} * {b[1]} - {a[2]} * {b[2]})", f"({a[1]} * {b[2]} + {a[2]} * {b[1]})")
        if b[0] == "r":
            return ("c", f"({a[1]} / {b[1]})", f"({a[2]} / {b[1]})")
        return self.quotient(a if a[0] == "c" else ("c", a[1], "0.0"), b)

    def quotient(self, a: tuple[str, ...], b: tuple[str, ...]) -> tuple[str, ...]:
        """``a / b`` for complex ``b``: Smith's algorithm, numpy's branches as selects."""
        (ar, ai), (br, bi) = a[1:], b[1:]
        big = self.atom(f"(abs({br}) >= abs({bi}))")
        rat = self.atom(f"({bi} / {br} if {big} else {br} / {bi})")
        scl = self.atom(f"(1.0 / ({br} + {bi} * {rat}) if {big} else 1.0 / ({bi} + {br} * {rat}))")
        return ("c", f"(({ar} + {ai} * {rat}) * {scl} if {big} else ({ar} * {rat} + {ai}) * {scl})",
                f"(({ai} - {ar} * {rat}) * {scl} if {big} else ({ai} * {rat} - {ar}) * {scl})")


def _bare(x: str) -> str:
    """``x`` without one pair of enclosing parentheses (when they enclose all of it)."""
    if not (x.startswith("(") and x.endswith(")")):
        return x
    depth = 0
    for k, ch in enumerate(x):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0 and k < len(x) - 1:
            return x
    return x[1:-1]


def _is_list_assignment(s: ast.stmt) -> bool:
    """``_c = [_zero] * rows`` (after renaming)."""
    return isinstance(s, ast.Assign) and isinstance(s.value, ast.BinOp) and isinstance(s.value.left, ast.List)


def _row(k: str, part: int) -> str:
    if k.isdigit():
        return f"res[{2 * int(k) + part} * {WIDTH} + i]"
    return f"res[(2 * ({k}) + {part}) * {WIDTH} + i]"


class _Kernel:
    """The block kernel of a renamed body: runs of assignments as loops, values crossing runs in ``sc``."""

    def __init__(self, body: list[ast.stmt], rename: _SingleAssignment):
        self.inputs, self.types, self.lists = rename.inputs, rename.types, rename.lists
        self.runs: list[list[ast.stmt]] = []
        self._collect(body)
        seen: dict[str, set[int]] = {}
        for k, run in enumerate(self.runs):
            for name in set().union(*(_names(s) for s in run)):
                seen.setdefault(name, set()).add(k)
        self.slot: dict[str, int] = {}
        for name in sorted(n for n, ks in seen.items() if len(ks) > 1 and n in self.types and n not in self.inputs):
            self.slot[name] = sum(2 if self.types[n] == "c" else 1 for n in self.slot)
        self.slots = max(1, sum(2 if self.types[n] == "c" else 1 for n in self.slot))
        self.low = _Lowering(self.types)
        self.lines: list[str] = []
        self.next_run = self.loops = 0

    def _collect(self, body: list[ast.stmt]) -> None:
        current = None
        for s in body:
            if isinstance(s, ast.Assign) and not _is_list_assignment(s):
                if current is None:
                    current = []
                    self.runs.append(current)
                current.append(s)
                continue
            current = None
            if isinstance(s, ast.If):
                self._collect(s.body)
                self._collect(s.orelse)
            else:  # a return or a per-order list: a run of its own
                self.runs.append([s])

    def source(self, name: str, body: list[ast.stmt]) -> str:
        """The kernel ``name(order, inp, sc, res, w)`` (``body``: the renamed body this was built from)."""
        self.lines = [f"def {name}(order, inp, sc, res, w):"]
        self._block(body, 1)
        return "\n".join(self.lines) + "\n"

    def _put(self, depth: int, text: str) -> None:
        self.lines.append("    " * depth + text)

    def _block(self, body: list[ast.stmt], depth: int) -> None:
        i = 0
        while i < len(body):
            s = body[i]
            if isinstance(s, ast.If):
                self._put(depth, f"if {ast.unparse(s.test)}:")
                self._block(s.body, depth + 1)
                if s.orelse:
                    self._put(depth, "else:")
                    self._block(s.orelse, depth + 1)
                i += 1
                continue
            run = self.runs[self.next_run]
            self.next_run += 1
            self._run(run, depth)
            i += len(run)

    def _load(self, name: str) -> list[str]:
        """Lines reading ``name`` (an argument or a value of another run) into a local of this loop.

        Each loop reads into names of its own (``_l<loop>_<k>``): numba's SSA pass is slow
        for names assigned in several places.
        """
        local = self.low.alias[name] = f"_l{self.loops}_{len(self.low.alias)}"
        if name in self.inputs:
            return [f"{local} = inp[{self.inputs.index(name)} * {WIDTH} + i]"]
        s = self.slot[name]
        if self.types[name] == "c":
            return [f"{local}r = sc[{s} * {WIDTH} + i]", f"{local}i = sc[{s + 1} * {WIDTH} + i]"]
        return [f"{local} = sc[{s} * {WIDTH} + i]"]

    def _store(self, name: str) -> list[str]:
        s = self.slot[name]
        if self.types[name] == "c":
            return [f"sc[{s} * {WIDTH} + i] = {name}r", f"sc[{s + 1} * {WIDTH} + i] = {name}i"]
        return [f"sc[{s} * {WIDTH} + i] = {name}"]

    def _run(self, run: list[ast.stmt], depth: int) -> None:
        s0 = run[0]
        if isinstance(s0, ast.Return) and isinstance(s0.value, ast.Name) and s0.value.id in self.lists:
            self._put(depth, "return")
            return
        if _is_list_assignment(s0):
            zero = s0.value.left.elts[0].id
            self.loops += 1
            self.low.alias = {}
            self._put(depth, f"for k in range({ast.unparse(s0.value.right)}):")
            self._put(depth + 1, "for i in range(w):")
            for line in self._load(zero):
                self._put(depth + 2, line)
            for part, x in enumerate(self.low.complex(ast.Name(zero, ast.Load()))):
                self._put(depth + 2, f"{_row('k', part)} = {x}")
            return
        self._loop(run, depth)
        if isinstance(s0, ast.Return):
            self._put(depth, "return")

    def _loop(self, run: list[ast.stmt], depth: int) -> None:
        """One ``for i in range(w)`` loop: load what the run reads, compute, store what others read."""
        defined: set[str] = set()
        loads: list[str] = []
        self.loops += 1
        self.low.lines, self.low.alias = [], {}
        for s in run:
            for name in sorted(_names(s.value)):
                if name in self.types and name not in defined and name not in self.low.alias:
                    loads += self._load(name)
            self._statement(s)
            if isinstance(s, ast.Assign) and isinstance(s.targets[0], ast.Name):
                defined.add(s.targets[0].id)
        self._put(depth, "for i in range(w):")
        for line in loads + self.low.lines:
            self._put(depth + 1, line)
        for line in [ln for name in sorted(defined & set(self.slot)) for ln in self._store(name)]:
            self._put(depth + 1, line)

    def _statement(self, s: ast.stmt) -> None:
        low = self.low
        if isinstance(s, ast.Return):
            elts = s.value.elts if isinstance(s.value, ast.List) else [s.value]
            for k, e in enumerate(elts):
                low.lines += [f"{_row(str(k), part)} = {x}" for part, x in enumerate(low.complex(e))]
            return
        target = s.targets[0]
        if isinstance(target, ast.Subscript):
            k = ast.unparse(target.slice)
            low.lines += [f"{_row(k, part)} = {x}" for part, x in enumerate(low.complex(s.value))]
            return
        name = target.id
        low.assign((f"{name}r", f"{name}i") if self.types[name] == "c" else (name,), s.value)


def vector_kernel(fn: ast.FunctionDef) -> VectorKernel | None:
    """The block kernel ``_v<name>`` of the body ``fn`` (arguments ``order, *reals``), or None.

    None when the body has a form outside the accepted subset (module docstring) or
    arguments other than ``order`` followed by real values: it stays on the scalar path.
    """
    args = [a.arg for a in fn.args.args]
    if not args or args[0] != "order" or fn.args.vararg or fn.args.kwonlyargs or fn.args.defaults:
        return None
    rename = _SingleAssignment(args[1:])
    try:
        body = rename.block(fn.body)
        kernel = _Kernel(body, rename)
        source = kernel.source(f"_v{fn.name}", body)
    except _NotVectorisable:
        return None
    return VectorKernel(fn.name, f"_v{fn.name}", source, kernel.slots)


def vector_kernels(module: ast.Module | str, bodies: list[str] | tuple[str, ...]) -> tuple[VectorKernel, ...]:
    """The block kernels of the functions named ``bodies`` in ``module`` (parsed or source text).

    Bodies that cannot be rewritten (see :func:`vector_kernel`) are left out.
    """
    wanted = set(bodies)
    tree = ast.parse(module) if isinstance(module, str) else module
    found = (vector_kernel(n) for n in tree.body if isinstance(n, ast.FunctionDef) and n.name in wanted)
    return tuple(k for k in found if k is not None)
