"""Module source from a :class:`~volterra_sym._derivation.Derivation`: context, templates, files.

One code path serves ``make derive``, the CLI and the in-memory path:
:func:`render_module` builds the template context (engine programs through
:mod:`~volterra_sym.codegen.straight`) and renders ``templates/module.py.jinja``;
:func:`write_module` writes the text atomically; :func:`compile_module` executes the
same text into a fresh module object.
"""

from __future__ import annotations

import ast
import re
import dataclasses
import linecache
import os
import tempfile
import textwrap
import types
from pathlib import Path
from typing import Any, Iterable

import jinja2
import sympy as sp

from .._derivation import Derivation
from ..errors import CodegenError
from .._harmonics import G, harmonic_program
from .._model import PolynomialODE
from .._probing import kernel_program, kernel_relation
from .._progress import progress_iter
from .printer import ComplexInverse, StrictNumPyPrinter
from .explicit import explicit_contributions
from .nested import horner, moduli_in_sums, nest_terms, push_numbers, use_moduli
from .straight import BLOCK_MAX, block_size, straight_line

__all__ = ["render_module", "write_module", "compile_module", "TEMPLATES", "template_environment"]

#: The folder of the jinja2 templates.
TEMPLATES = Path(__file__).resolve().parent / "templates"

_BUILTIN = ("harmonic", "harmonic_orders", "amplitude", "convergence")


def template_environment(extra_dirs: Iterable[str | os.PathLike] = ()) -> jinja2.Environment:
    """The jinja2 environment: StrictUndefined, trim/lstrip blocks, the ``pyrepr``/``pyexpr`` filters."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader([str(TEMPLATES), *map(str, extra_dirs)]),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["pyrepr"] = repr
    env.filters["pyexpr"] = lambda expr, real=(): StrictNumPyPrinter(real=real).doprint(sp.sympify(expr))
    env.globals["cse_lines"] = _cse_lines
    return env


def _cse_lines(outputs: dict, real: Iterable[str] = ()) -> list[str]:
    """For extras: ``name = expr`` lines for ``outputs`` (dict name -> sympy expr) through CSE."""
    names = list(outputs)
    stages = straight_line([], [("out", [], [sp.sympify(outputs[n]) for n in names])], real=real)
    lines = list(stages[0].lines)
    lines += [f"{n} = {v}" for n, v in zip(names, stages[0].values)]
    return lines


# ---------------------------------------------------------------------- context
def _public_symbols(der: Derivation) -> dict[str, sp.Symbol]:
    return {n: der.symbol(n) for n, _ in der.public}


def _arg_doc(der: Derivation, name: str) -> str:
    if name in der.argument_docs:
        return der.argument_docs[name]
    if name == "Omega":
        return "Forcing frequency (rad/s) of u(t) = Q0 sin(Omega t)."
    if name == "Q0":
        return "Forcing amplitude of u(t) = Q0 sin(Omega t)."
    subs = der.substitution_map
    if name in der.param_names and name not in subs:
        return f"Parameter {name} of the ODE."
    uses = [f"{k} = {sp.sstr(v)}" for k, v in subs.items() if name in {s.name for s in v.free_symbols}]
    return "Enters through " + "; ".join(uses) + "."


def _args_ctx(der: Derivation, items) -> list[dict]:
    return [
        {"name": n, "default": None if d is None else repr(d), "doc": _arg_doc(der, n)}
        for n, d in items
    ]


def _signature(items) -> str:
    return ", ".join(n if d is None else f"{n}={d!r}" for n, d in items)


def _fix_denominator(expr: sp.Expr) -> sp.Expr:
    """``1/L(j m Omega)`` as ``ComplexInverse(re, im)`` with real ``re``, ``im`` (real arguments)."""
    den = sp.expand(1 / expr)
    re, im = den.as_real_imag()
    if re.has(sp.re, sp.im, sp.Abs, sp.arg) or im.has(sp.re, sp.im, sp.Abs, sp.arg):
        return expr
    if im == 0:
        return 1 / sp.expand(re)
    return ComplexInverse(sp.expand(re), sp.expand(im))


def _harmonic_ctx(der: Derivation, real: list[str]) -> tuple[list[dict], tuple, dict]:
    N = der.orders
    prog = harmonic_program(der.ode, N, conjugate=True)
    values = der.internal_values()
    rename = {s: sp.Symbol("_" + s.name) for s, _ in prog.assignments}
    asg = []
    for s, e in prog.assignments:
        e = sp.sympify(e).xreplace(values).xreplace(rename)
        if s.name.startswith("G_"):
            e = _fix_denominator(e)
        asg.append((rename[s], e))
    outputs = {k: sp.sympify(v).xreplace(rename) for k, v in prog.outputs.items()}
    gsyms = {rename[s] for s, _ in prog.assignments if s.name.startswith("G_")}
    invariant = set(_public_symbols(der).values()) | gsyms
    top = max(der.harmonics)
    nonzero = {m: tuple(n for n in range(1, N + 1) if outputs.get((n, m), 0) != 0) for m in range(top + 1)}
    supported = tuple(m for m in range(top + 1) if m in der.harmonics or not nonzero[m])
    explicit = explicit_contributions(der.ode, N, [m for m in supported if nonzero[m]])
    gdefs = {sym: e for sym, e in asg if sym in gsyms}
    harm = []
    for m in progress_iter(supported, desc=f"{der.name}: harmonics", unit="harmonic"):
        orders = nonzero[m]
        stages_in = []
        done: set = set()
        for n in orders:
            pp = prog.pruned([(q, m) for q in orders if q <= n])
            tg = [rename[s] for s, _ in pp.assignments if rename[s] not in done]
            done |= set(tg)
            stages_in.append((n, tg, [outputs[(n, m)]]))
        stages = straight_line(asg, stages_in, real=real, invariant=invariant) if stages_in else []
        entry = {
            "m": m,
            "orders": orders,
            "stages": [{"n": st.key, "lines": st.lines, "value": st.values[0], "scaled": st.values[0]} for st in stages],
            "explicit": None,
        }
        if m in explicit:
            entry["explicit"] = _explicit_path(explicit[m], stages, gdefs, values, real)
        entry["blocks"], entry["blocks_orders"] = _blocks(entry, N)
        harm.append(entry)
    return harm, supported, {m: nonzero[m] for m in supported}


_OP = re.compile(r"\*\*|[*/+]|(?<![(e])-|np\.")


def _inverse_ops(text: str) -> int:
    """Operations hidden in ``_inverse(re, nim)`` calls that compute ``1/(re**2 + nim**2)`` themselves."""
    ops, start = 0, 0
    while (i := text.find("_inverse(", start)) >= 0:
        depth, commas, j = 0, 0, i + len("_inverse(")
        while j < len(text) and depth >= 0:
            depth += {"(": 1, ")": -1}.get(text[j], 0)
            commas += text[j] == "," and depth == 0
            j += 1
        ops += 4 if commas == 1 else 0
        start = j
    return ops


def _cost(stages) -> list[int]:
    """Cumulative count of numpy operations after each stage (a proxy for run time)."""
    total, out = 0, []
    for st in stages:
        lines = [ln.split("=", 1)[1] for ln in st.lines if "=" in ln] + list(st.values)
        total += sum(len(_OP.findall(t)) + _inverse_ops(t) + 1 for t in lines)
        out.append(total)
    return out


def _explicit_path(forms: dict, dp_stages, gdefs: dict, values: dict, real: list[str]) -> dict | None:
    """Closed-form paths where they are cheaper than the recursion, or ``None``.

    ``stages``: the factored ``c_n(m)`` one by one (``harmonic_orders``) up to order
    ``K``; ``truncations``: one nested body per truncation order (``harmonic``).
    """
    gmap = {}
    for sym in gdefs:
        k = int(sym.name[3:])
        gmap[G(k)] = sym
        if k:
            gmap[G(-k)] = sp.conjugate(sym)
    orders = sorted(forms)
    exprs = {n: forms[n].xreplace(values).xreplace(gmap) for n in orders}
    # |G_k|**2 = 1/(re**2 + im**2) is real and comes with G_k: products G_k conj(G_k) use it
    moduli = {}
    for sym, e in gdefs.items():
        if isinstance(e, ComplexInverse):
            moduli[sym] = (sp.Symbol(f"_R{sym.name[2:]}", real=True), e)
    exprs = {n: use_moduli(e, {g: r for g, (r, _) in moduli.items()}) for n, e in exprs.items()}
    # a common imaginary unit is applied once, to the sum
    scaled = all(sp.I in sp.Mul.make_args(e) for e in exprs.values())
    if scaled:
        exprs = {n: e / sp.I for n, e in exprs.items()}
    used = set().union(*(e.free_symbols for e in exprs.values()))
    asg = _g_assignments(gdefs, moduli, used)
    stages = straight_line(asg, [(n, [], [exprs[n]]) for n in orders], real=real)
    ex_cost = _cost(stages)
    dp_cost = dict(zip([st.key for st in dp_stages], _cost(dp_stages)))
    K = 0  # the per-order forms are used up to order K (0: not at all)
    for n, c in zip(orders, ex_cost):
        if c < dp_cost.get(n, 0):
            K = n
    keep = [st for st in stages if st.key <= K]
    realness = StrictNumPyPrinter(real=[*real, *(r.name for r, _ in moduli.values())])
    realness.real_names |= {sym.name for sym, e in gdefs.items() if realness.is_real(e)}
    truncations = _nested_truncations(forms, gmap, values, moduli, gdefs, real, realness, dp_cost)
    if not keep and not truncations:
        return None
    # a real first term (e.g. the static offset at order 2) is made complex: the result is complex128
    first_real = bool(keep) and realness.is_real(exprs[keep[0].key])
    return {
        "first_real": first_real,
        "K": K,
        "scale": "1j" if scaled else "",
        # the first term is a fresh product (not an alias of a temporary): accumulate in place
        "inplace": first_real or bool(keep) and not keep[0].values[0].isidentifier(),
        "stages": [
            {"n": st.key, "lines": st.lines, "value": f"({st.values[0]})*1j" if scaled else st.values[0],
             "scaled": st.values[0]}
            for st in keep
        ],
        "truncations": truncations,
    }


def _blocks(entry: dict, top: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Block sizes of ``_c{m}`` and ``_c{m}_orders`` for the truncation orders ``1..top``."""
    dp = entry["stages"]
    ex = entry["explicit"]
    truncs = ex["truncations"] if ex else []
    staged = ex["stages"] if ex else []
    one, rows = [], []
    for N in range(1, top + 1):
        dp_lines = [ln for st in dp if st["n"] <= N for ln in st["lines"]]
        body = [t for t in truncs if t["n"] <= N]
        if truncs and N <= truncs[-1]["n"]:
            one.append(block_size(body[-1]["lines"]) if body else BLOCK_MAX)
        else:
            one.append(block_size(dp_lines))
        if ex and N <= ex["K"]:
            rows.append(block_size([ln for st in staged if st["n"] <= N for ln in st["lines"]], rows=N))
        else:
            rows.append(block_size(dp_lines, rows=N))
    return tuple(one), tuple(rows)


def _g_assignments(gdefs: dict, moduli: dict, used: set) -> list[tuple[sp.Symbol, sp.Expr]]:
    """The ``G_k`` definitions ``used`` needs; ``R_k = |G_k|**2`` first where used, shared by ``G_k``."""
    asg = []
    for sym, g in gdefs.items():
        r = moduli.get(sym)
        if r is not None and (sym in used or r[0] in used):
            re, im = g.args[:2]
            asg.append((r[0], 1 / (re**2 + im**2)))
            asg.append((sym, ComplexInverse(re, im, r[0])))
        elif sym in used:
            asg.append((sym, g))
    return asg


def _nested_truncations(forms: dict, gmap: dict, values: dict, moduli: dict, gdefs: dict, real: list[str],
                        realness: StrictNumPyPrinter, dp_cost: dict) -> list[dict]:
    """One straight-line body per truncation order ``N``: the nested sum of ``c_n(m)``, ``n <= N``.

    Bodies are kept up to the highest truncation where they cost fewer printed
    operations than the recursion; each returns ``_c`` (see
    :mod:`~volterra_sym.codegen.nested` and ``straight._nested_assign``).
    """
    out = []
    orders = sorted(forms)
    rmap = {g: r for g, (r, _) in moduli.items()}
    acc = sp.Symbol("_c")
    cheaper = []
    for N in orders:
        e = nest_terms([forms[n] for n in orders if n <= N]).xreplace(values).xreplace(gmap)
        e = push_numbers(use_moduli(e, rmap), sp.S.One)
        e = horner(moduli_in_sums(e, {r: g for g, r in rmap.items()}))
        asg = [*_g_assignments(gdefs, moduli, e.free_symbols), (acc, e)]
        (st,) = straight_line(asg, [(N, [acc], [acc])], real=real, nested=True)
        cheaper.append(_cost([st])[0] < dp_cost.get(N, 0))
        # a real sum (e.g. the static offset at order 2) is returned as complex128
        out.append({"n": N, "lines": st.lines, "value": st.values[0] + (" + 0j" if realness.is_real(e) else "")})
    # up to the highest truncation where the nested form is cheaper than the recursion
    last = max((i for i, c in enumerate(cheaper) if c), default=-1)
    return out[: last + 1]


def _kernel_ctx(der: Derivation, real: list[str]) -> list[dict]:
    values = der.internal_values()
    kargs = der.kernel_arguments
    kcall = ", ".join(n for n, _ in kargs)
    out = []
    for n in progress_iter(range(1, der.orders + 1), desc=f"{der.name}: kernels", unit="order"):
        prog = kernel_program(der.ode, n)
        svars = [s.name for s in prog.inputs[:n]]
        rename = {s: sp.Symbol("_" + s.name) for s, _ in prog.assignments}
        params = {p: values[p] for p in der.ode.params}
        asg = [(rename[s], sp.sympify(e).xreplace(params).xreplace(rename)) for s, e in prog.assignments]
        value = sp.sympify(prog.outputs[n]).xreplace(params).xreplace(rename)
        rel = kernel_relation(der.ode, n)
        ctx: dict[str, Any] = {
            "n": n,
            "svars": svars,
            "signature": ", ".join(svars) + (", " + _signature(kargs) if kargs else ""),
            "call": ", ".join(svars) + (", " + kcall if kcall else ""),
            "names": tuple(svars) + tuple(a for a, _ in kargs),
            "relation": [],
            "zero_note": "",
        }
        if value == 0:
            ctx["summary"] = f"Kernel H{n}: identically zero for this system."
            ctx["zero_note"] = rel.note.capitalize() + "." if rel.note else "Identically zero."
            ctx["lines"] = []
            ctx["value"] = "(" + " + ".join(ctx["names"]) + ") * 0j"  # numpy operand first
        else:
            ctx["summary"] = f"Kernel H{n}({', '.join(svars) if n <= 3 else f's1, ..., s{n}'}) of order {n} (block form)."
            text = f"H_{n}({', '.join(svars)}) = {sp.sstr(rel.rhs)}"
            ctx["relation"] = textwrap.wrap(text, 76, subsequent_indent="    ", break_on_hyphens=False)
            st = straight_line(asg, [(n, [s for s, _ in asg], [value])], real=real, invariant=())[0]
            ctx["lines"] = st.lines
            ctx["value"] = st.values[0]
        out.append(ctx)
    return out


def _source_label(der: Derivation, root: str | os.PathLike | None) -> str:
    if der.path is None:
        return f"<in-memory derivation {der.name!r}>"
    path = Path(der.path).resolve()
    if root is not None:
        try:
            return path.relative_to(Path(root).resolve()).as_posix()
        except ValueError:
            pass
    return path.name


def render_module(der: Derivation, *, root: str | os.PathLike | None = None, template: str = "module.py.jinja") -> str:
    """The generated module's source text for ``der``.

    Parameters
    ----------
    der : Derivation
    root : path, optional
        Directory the header's derivation path is relative to (``make derive``
        uses the parent of the output folder: the project root).
    template : str
        The top-level template (``module.py.jinja``; other back ends, e.g. numba,
        include its sections from their own top-level template).

    Raises
    ------
    CodegenError
        The derivation cannot be turned into code (bad names, an expression the
        strict printer does not support, a missing extra template).
    """
    if not isinstance(der, Derivation):
        raise CodegenError(f"`der` must be a Derivation; got {type(der).__name__}")
    env, ctx = _context(der, root)
    text = env.get_template(template).render(ctx)
    text = re.sub(r"\n{4,}", "\n\n\n", text)  # at most two blank lines between sections
    try:
        ast.parse(text)
    except SyntaxError as exc:  # pragma: no cover - a template bug, never user input
        raise CodegenError(f"generated code for {der.name!r} does not parse: {exc}") from exc
    return text


# the last context built: back ends rendering the same derivation right after (numba) reuse it
_LAST_CONTEXT: list = []


def _context(der: Derivation, root) -> tuple[jinja2.Environment, dict]:
    if _LAST_CONTEXT and _LAST_CONTEXT[0] is der and _LAST_CONTEXT[1] == root:
        return _LAST_CONTEXT[2], _LAST_CONTEXT[3]
    real = [n for n, _ in der.public]
    harm, supported, nonzero = _harmonic_ctx(der, real)
    kernels = _kernel_ctx(der, real)
    extra_dirs = [str(Path(der.path).resolve().parent)] if der.path else []
    env = template_environment(extra_dirs)
    label = _source_label(der, root)
    description = textwrap.wrap(" ".join(der.description.split()), 88) if der.description else []
    ctx: dict[str, Any] = {
        "name": der.name,
        "title": f"{der.name}: generated Volterra-series evaluators for {der.ode.equation_str()}.",
        "source_file": label,
        "equation": der.ode.equation_str(),
        "linear_operator": sp.sstr(der.ode.L),
        "description": description,
        "source": textwrap.wrap("Source: " + " ".join(der.source.split()), 88) if der.source.strip() else [],
        "max_order": der.orders,
        "supported_m": supported,
        "zero_m": tuple(m for m in supported if not nonzero[m]),
        "nonzero_orders": nonzero,
        "argument_names": tuple(n for n, _ in der.public),
        "kernel_argument_names": tuple(n for n, _ in der.kernel_arguments),
        "public": _args_ctx(der, der.public),
        "kernel_arguments": _args_ctx(der, der.kernel_arguments),
        "signature": _signature(der.public),
        "call": ", ".join(n for n, _ in der.public),
        "kernel_call": ", ".join(n for n, _ in der.kernel_arguments),
        "kernels": kernels,
        "harm": harm,
        "derivation": der,
    }
    extras, extra_names = [], []
    for template_name, extra_ctx in der.extras:
        try:
            tmpl = env.get_template(template_name)
        except jinja2.TemplateNotFound:
            raise CodegenError(
                f"extra template {template_name!r} of derivation {der.name!r} not found in "
                f"{[str(TEMPLATES), *extra_dirs]}"
            ) from None
        text = tmpl.render({**ctx, **dict(extra_ctx)}).strip("\n")
        extras.append(text)
        extra_names += _defined_names(text, template_name)
    ctx["overridden"] = sorted(set(extra_names) & set(_BUILTIN))
    ctx["extras"] = extras
    ctx["extra_names"] = [n for n in extra_names if n not in _BUILTIN]
    exports = [f"H{k['n']}" for k in kernels] + ["KERNELS", *_BUILTIN, "ArgumentError"]
    exports += [n for n in extra_names if n not in exports]
    ctx["exports"] = exports
    _LAST_CONTEXT[:] = [der, root, env, ctx]
    return env, ctx


def _defined_names(text: str, template_name: str) -> list[str]:
    try:
        tree = ast.parse(text)
    except SyntaxError as exc:
        raise CodegenError(f"extra template {template_name!r} renders invalid Python: {exc}") from None
    names = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            names.append(node.name)
    return names


# ------------------------------------------------------------------ outputs
def write_module(der: Derivation, out_dir: str | os.PathLike, *, root: str | os.PathLike | None = None) -> Path:
    """Render ``der`` and write ``out_dir/<name>.py`` atomically (temporary file, then rename).

    The file is rewritten only when its bytes change (so ``make derive`` is idempotent
    and leaves modification times alone).
    """
    text = render_module(der, root=root if root is not None else Path(out_dir).resolve().parent)
    return write_atomic(Path(out_dir), der.name, text)


def write_atomic(out: Path, name: str, text: str) -> Path:
    """Write ``out/<name>.py`` through a temporary file and a rename; skip identical bytes."""
    out.mkdir(parents=True, exist_ok=True)
    target = out / f"{name}.py"
    data = text.encode("utf-8")
    if target.exists() and target.read_bytes() == data:
        return target
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=out)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return target


def compile_module(
    obj: Derivation | PolynomialODE,
    *,
    name: str | None = None,
    orders: int = 7,
    harmonics: Iterable[int] = (1,),
    **derivation_kwargs: Any,
) -> types.ModuleType:
    """The generated module for an ODE or a derivation, compiled in memory (no file written).

    Same templates, same contract and same numbers as ``generated/<name>.py``.

    Parameters
    ----------
    obj : Derivation or PolynomialODE
        A derivation, or an ODE (then ``name``, ``orders``, ``harmonics`` and any
        other :class:`Derivation` field are taken from the keywords).
    name : str, optional
        Module name (default: the derivation's, or ``"oscillator"`` for an ODE).

    Returns
    -------
    types.ModuleType
        With ``H1..HN``, ``harmonic``, ``harmonic_orders``, ``amplitude``,
        ``convergence`` and the constants of a generated module; its source is in
        ``module.__source__``.

    Examples
    --------
    >>> import sympy as sp
    >>> from volterra_sym import PolynomialODE
    >>> t = sp.Symbol("t"); y, u = sp.Function("y")(t), sp.Function("u")(t)
    >>> k, zeta, a = sp.symbols("k zeta a")
    >>> ode = PolynomialODE(y.diff(t, 2) + zeta*y.diff(t) + k*y + a*y**3 - u, y, u)
    >>> mod = compile_module(ode, orders=5, harmonics=(1, 3))
    >>> float(mod.amplitude(1.2, a=0.1, k=1.0, zeta=0.2, Q0=0.3)) > 0
    True
    """
    if isinstance(obj, PolynomialODE):
        der = Derivation(name=name or "oscillator", ode=obj, orders=orders, harmonics=tuple(harmonics), **derivation_kwargs)
    elif isinstance(obj, Derivation):
        if derivation_kwargs or name is not None:
            der = dataclasses.replace(obj, name=name or obj.name, **derivation_kwargs)
        else:
            der = obj
    else:
        raise CodegenError(f"`obj` must be a Derivation or a PolynomialODE; got {type(obj).__name__}")
    text = render_module(der)
    filename = f"<volterra_sym.generated {der.name} (in memory)>"
    module = types.ModuleType(der.name, f"in-memory module for {der.name}")
    module.__file__ = filename
    module.__source__ = text
    linecache.cache[filename] = (len(text), None, text.splitlines(keepends=True), filename)
    exec(compile(text, filename, "exec"), module.__dict__)
    return module
