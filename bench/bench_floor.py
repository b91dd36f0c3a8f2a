"""Benchmark: the floor of the recursion -- its convolution alone, against the bare H1 passes.

The speed targets of issues 12 and 13 compare a generated order-7 line with a bare numpy pass
evaluating ``H_1`` only. This benchmark measures how much of a generated body no rearrangement
of the solver can remove: the **convolution** (the product tables ``_P``/``_Ph``, the solves
``_Y`` collected over them, their conjugates and the sums ``_acc`` -- the statements of the
polynomial-cost recursion itself), timed with every other statement (``1/L``, ``1/det L`` and
the solver coefficients, functions of the arguments only) computed beforehand, on the same
cache-sized blocks as the body. It prints, in one run, interleaved, best of ``--repeat``:

* ``bare``: the bare pass of the target (numpy on the whole ``--points`` arrays);
* ``body``: the generated body over the blocks (as ``harmonic`` runs it, without the checks);
* ``convolution``: the convolution statements alone over the same blocks;

and the convolution's numpy operations per point. For the two-tone line it also counts the terms
of the expanded closed form of ``c_n(1, 0)`` (:func:`closed_form_terms`): what a closed-form
evaluator would sum instead of the recursion. ``convolution / bare`` is a lower bound on
``generated / bare`` for any numpy evaluator that runs this recursion; with it above a target,
the target needs a different algorithm (``harmonic`` also pays the stability test and the output
copies). The statements are classified on the body's source (``ast``), not rewritten.

Run with ``PYTHONPATH=. .venv/bin/python -m bench.bench_floor`` (``--points``, ``--repeat``).
"""

from __future__ import annotations

import argparse
import ast
import inspect
import textwrap

import numpy as np

from bench._common import interleaved, machine_line
from bench.bench_system import _points as system_points
from bench.bench_system import bare_h1 as system_bare
from bench.bench_two_tone import PARAMS as TONE_PARAMS
from bench.bench_two_tone import Q as TONE_Q
from bench.bench_two_tone import bare_h1 as tone_bare
from volterra_sym.generated import duffing_two_tone, two_dof

CONVOLUTION = ("_P", "_Ph", "_Y", "_acc")


def closed_form_terms(order: int) -> dict[int, int]:
    """Terms of the expanded closed forms ``c_n(1, 0)``, ``n <= order``, of the two-tone quadratic-cubic Duffing.

    ``c_n(m) = G(m) [b sum c_{n1}(m1) c_{n2}(m2) + a sum c c c]`` over the lower orders and
    lines, ``c_1(+-e_k) = U(+-e_k)``: expanded as polynomials in ``a``, ``b``, the four input
    lines and one ``G`` per line (exact integer coefficients), the number of distinct monomials.
    """
    def lines(n):
        return [(p, q) for p in range(-n, n + 1) for q in range(-n, n + 1)
                if abs(p) + abs(q) <= n and (abs(p) + abs(q) - n) % 2 == 0]

    def mul(x, y):
        out: dict = {}
        for kx, vx in x.items():
            for ky, vy in y.items():
                k = tuple(sorted({**dict(kx), **{v: dict(kx).get(v, 0) + e for v, e in ky}}.items()))
                out[k] = out.get(k, 0) + vx * vy
        return {k: v for k, v in out.items() if v}

    def var(v):
        return {((v, 1),): 1}

    memo: dict = {}

    def c(n, m):
        if abs(m[0]) + abs(m[1]) > n or (abs(m[0]) + abs(m[1]) - n) % 2:
            return {}
        if (n, m) not in memo:
            if n == 1:
                memo[(n, m)] = var(("U", m))
            else:
                acc: dict = {}
                for n1 in range(1, n):
                    for m1 in lines(n1):
                        pair = mul(c(n1, m1), c(n - n1, (m[0] - m1[0], m[1] - m1[1])))
                        for k, v in mul(pair, var(("b",))).items():
                            acc[k] = acc.get(k, 0) + v
                        for n2 in range(1, n - n1):
                            for m2 in lines(n2):
                                rest = (m[0] - m1[0] - m2[0], m[1] - m1[1] - m2[1])
                                triple = mul(mul(c(n1, m1), c(n2, m2)), c(n - n1 - n2, rest))
                                for k, v in mul(triple, var(("a",))).items():
                                    acc[k] = acc.get(k, 0) + v
                memo[(n, m)] = mul({k: v for k, v in acc.items() if v}, var(("G", m)))
        return memo[(n, m)]

    return {n: len(c(n, (1, 0))) for n in range(1, order + 1, 2)}


def _target(stmt: ast.stmt) -> str | None:
    if isinstance(stmt, (ast.Assign, ast.AugAssign)):
        node = stmt.targets[0] if isinstance(stmt, ast.Assign) else stmt.target
        return node.id if isinstance(node, ast.Name) else None
    return None


def _is_convolution(stmt: ast.stmt, names: set) -> bool:
    """A table, solve or sum statement, or a temporary read from one (a conjugate of a state)."""
    name = _target(stmt)
    if name is None:
        return False
    if name.startswith(CONVOLUTION):
        return True
    value = stmt.value
    return any(isinstance(n, ast.Name) and n.id in names for n in ast.walk(value))


def split_body(fn, order: int) -> tuple[list[ast.stmt], list[ast.stmt]]:
    """The statements of ``fn`` up to ``order``: (argument-only ones, convolution ones)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    body = tree.body[0].body[1:]  # without the docstring
    pre, conv, conv_names = [], [], set()
    for stmt in body:
        if isinstance(stmt, ast.If):  # ``if order < k: return``: truncation
            if stmt.test.comparators[0].value > order:
                break
            continue
        if isinstance(stmt, (ast.Delete, ast.Return)):
            continue
        if _is_convolution(stmt, conv_names):
            conv.append(stmt)
            conv_names.add(_target(stmt))
        else:
            pre.append(stmt)
    return pre, conv


def _compiled(stmts: list[ast.stmt]) -> object:
    return compile(ast.Module(body=stmts, type_ignores=[]), "<floor>", "exec")


def floor_case(module, fn, order: int, blocks: int, values: list) -> tuple:
    """(body over blocks, convolution over blocks, array ops per point of the convolution)."""
    pre, conv = split_body(fn, order)
    names = list(inspect.signature(fn).parameters)[1:]
    pre_code, conv_code, scope = _compiled(pre), _compiled(conv), vars(module)
    size = max(np.size(v) for v in values)
    envs = []
    with np.errstate(all="ignore"):
        for i in range(0, size, blocks):
            env = dict(scope)
            env.update({n: (v[i:i + blocks] if np.ndim(v) else v) for n, v in zip(names, values)})
            exec(pre_code, env)  # the generated module's own statements
            envs.append(env)

    def body():
        with np.errstate(all="ignore"):
            for i in range(0, size, blocks):
                fn(order, *[v[i:i + blocks] if np.ndim(v) else v for v in values])

    def convolution():
        with np.errstate(all="ignore"):
            for env in envs:
                exec(conv_code, dict(env))

    ops = sum(sum(isinstance(n, (ast.BinOp, ast.UnaryOp, ast.Call)) for n in ast.walk(s)) + isinstance(s, ast.AugAssign)
              for s in conv)
    return body, convolution, ops


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10**6)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    print(machine_line())
    p = system_points(args.points, 0)
    rng = np.random.default_rng(0)
    om1, om2 = rng.uniform(0.2, 3.0, args.points), rng.uniform(0.2, 3.0, args.points)
    tone_args = [om1, om2, *TONE_PARAMS.values(), *TONE_Q]
    cases = {
        "two_dof c(1), order 7 (issue 12, target 5x)":
            (two_dof, two_dof._c1, two_dof._BLOCKS[two_dof._c1][6], list(p), lambda: system_bare(*p[:5]), 5.0),
        "duffing_two_tone c(1,0), order 7 (issue 13, target 10x)":
            (duffing_two_tone, duffing_two_tone._c1_0, duffing_two_tone._BLOCKS[duffing_two_tone._c1_0][6],
             tone_args, lambda: tone_bare(om1, om2), 10.0),
    }
    out = {}
    for title, (mod, fn, blocks, values, bare, target) in cases.items():
        body, conv, ops = floor_case(mod, fn, 7, blocks, values)
        t = interleaved({"bare": bare, "body": body, "convolution": conv}, args.repeat)
        base = t["bare"][0]
        print(f"\n{title}: {args.points} points, blocks of {blocks}, best (median) of {args.repeat}")
        for name, (best, median) in t.items():
            print(f"  {name:12s} {best * 1e3:8.1f} ms ({median * 1e3:.1f})  {best / base:6.2f} x bare")
        floor = t["convolution"][0] / base
        print(f"  the convolution alone: {ops} numpy operations per point, {floor:.2f} x bare "
              f"({'below' if floor < target else 'ABOVE'} the {target:g}x target)")
        out[title] = {"body": t["body"][0] / base, "convolution": floor, "ops": ops}
    terms = closed_form_terms(7)
    print("\ntwo-tone c_n(1, 0) expanded closed forms, terms per order: "
          + ", ".join(f"n = {n}: {k}" for n, k in terms.items()))
    out["closed form terms"] = terms
    return out


if __name__ == "__main__":
    main()
