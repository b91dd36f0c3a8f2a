"""The strict numpy printer: sympy expressions to numpy source text, or an error.

:class:`StrictNumPyPrinter` is a :class:`sympy.printing.numpy.NumPyPrinter`
subclass in the spirit of SymForce's code printers: it prints the small set of
nodes a generated evaluator needs and refuses everything else at generation time,
so an unsupported construct can never turn into wrong code. Beyond the parent it

* imports numpy as ``np`` and prints ``np.<name>``;
* prints ``I`` as ``1j``, rationals and floats as exact-round-trip float literals
  (``repr(float(...))``), and integer powers as repeated products or ``1/x**n``;
* prints ``conjugate(x)`` as ``np.conjugate(x)``;
* orders sums and products for numpy: positive terms first and binary ``-`` for
  negative ones (no unary minus on complex arrays), real factors first so that
  numeric coefficients and signs are applied to real (float) operands, complex
  numeric constants last (see :meth:`StrictNumPyPrinter._print_Mul`);
* whitelists the elementwise functions (``exp``, ``log``, ``sqrt``, trigonometric,
  hyperbolic, ``Abs``, ``re``, ``im``, ``sign``) and raises
  :class:`~volterra_sym.errors.CodegenError` for any other node.
"""

from __future__ import annotations

import keyword
from typing import Iterable

import sympy as sp
from sympy.printing.codeprinter import PrintMethodNotImplementedError
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import PRECEDENCE

from ..errors import CodegenError

__all__ = ["StrictNumPyPrinter", "ComplexInverse", "ScaledComplex", "ALLOWED_FUNCTIONS"]

#: sympy function classes the printer accepts, with their numpy spelling.
ALLOWED_FUNCTIONS: dict[str, str] = {
    "exp": "exp",
    "log": "log",
    "sin": "sin",
    "cos": "cos",
    "tan": "tan",
    "asin": "arcsin",
    "acos": "arccos",
    "atan": "arctan",
    "sinh": "sinh",
    "cosh": "cosh",
    "tanh": "tanh",
    "Abs": "abs",
    "re": "real",
    "im": "imag",
    "sign": "sign",
    "conjugate": "conjugate",
    "atan2": "arctan2",
}

class ComplexInverse(sp.Function):
    """``1/(re + I*im)`` of real ``re``, ``im``: printed as the runtime helper ``_inverse(re, -im)``.

    Generated modules compute ``G_m = 1/L(j m Omega)`` this way: one real division
    and no complex construction of ``L`` (the runtime helper writes the real and
    imaginary parts of numpy results in place). Zero gives nan. An optional third
    argument is ``1/(re**2 + im**2)`` when the caller has it (it is ``|result|**2``).
    """

    nargs = (2, 3)


class ScaledComplex(sp.Function):
    """``(re + I*im)*scale`` of real ``re``, ``im``, ``scale``: printed as the runtime helper ``_inverse(re, im, scale)``.

    The helper writes the two real products into the real and imaginary parts of a new
    complex array: no operation mixes a real and a complex array. System bodies assemble
    their solver coefficients this way (:mod:`volterra_sym.codegen._system_solver`).
    """

    nargs = 3


_ALLOWED_NODES = (
    ComplexInverse,
    ScaledComplex,
    sp.Add,
    sp.Mul,
    sp.Pow,
    sp.Symbol,
    sp.Integer,
    sp.Rational,
    sp.Float,
    type(sp.I),
    type(sp.pi),
    type(sp.E),
)


class StrictNumPyPrinter(NumPyPrinter):
    """Print sympy expressions as numpy code; raise :class:`CodegenError` on anything unsupported.

    Parameters
    ----------
    settings : dict, optional
        Passed to :class:`sympy.printing.numpy.NumPyPrinter`; ``strict`` is forced on
        and ``fully_qualified_modules`` is forced off (numpy is imported as ``np``).
    """

    _module = "np"
    printmethod = "_volterra_numpy"

    def __init__(self, settings: dict | None = None, real: Iterable[str] = ()) -> None:
        settings = dict(settings or {})
        #: names of symbols known to hold real (float) values
        self.real_names: set[str] = set(real)
        settings["strict"] = True
        settings["fully_qualified_modules"] = True
        super().__init__(settings)
        self._module = "np"
        self.known_functions = {k: "np." + v for k, v in ALLOWED_FUNCTIONS.items()}
        self.known_constants = {"Pi": "np.pi", "Exp1": "np.e"}

    # -- entry point ---------------------------------------------------------
    def doprint(self, expr, assign_to=None) -> str:  # type: ignore[override]
        """Print ``expr`` after checking every node against the whitelist."""
        expr = sp.sympify(expr)
        for node in sp.preorder_traversal(expr):
            if isinstance(node, _ALLOWED_NODES):
                if isinstance(node, sp.Pow) and not node.exp.is_number:
                    raise CodegenError(
                        f"cannot generate code for the power {node} with a symbolic exponent; "
                        f"only numeric exponents are supported"
                    )
                continue
            if isinstance(node, sp.Function) and type(node).__name__ in ALLOWED_FUNCTIONS:
                continue
            raise CodegenError(
                f"cannot generate numpy code for the {type(node).__name__} node {node}: the "
                f"strict printer supports +, *, numeric powers, numbers, I, pi, E and the functions "
                f"{', '.join(sorted(ALLOWED_FUNCTIONS))}"
            )
        try:
            return super().doprint(expr, assign_to)
        except PrintMethodNotImplementedError as exc:  # pragma: no cover - whitelist first
            raise CodegenError(f"cannot generate numpy code for {expr}: {exc}") from exc

    def _module_format(self, fqn: str, register: bool = True) -> str:
        if fqn.startswith("numpy."):
            fqn = "np." + fqn[len("numpy.") :]
        return super()._module_format(fqn, register)

    # -- atoms ---------------------------------------------------------------
    def _print_ImaginaryUnit(self, expr) -> str:
        return "1j"

    def _print_Integer(self, expr) -> str:
        return str(int(expr))

    def _print_Rational(self, expr) -> str:
        return repr(float(expr))

    def _print_Half(self, expr) -> str:
        return "0.5"

    def _print_Float(self, expr) -> str:
        return repr(float(expr))

    def _print_Symbol(self, expr) -> str:
        name = expr.name
        if not name.isidentifier() or keyword.iskeyword(name):
            raise CodegenError(f"symbol {name!r} is not a valid Python identifier")
        return name

    # -- realness ------------------------------------------------------------
    def is_real(self, expr: sp.Expr) -> bool:
        """Whether ``expr`` evaluates to a real (float) array: real symbols and numbers only."""
        if expr.is_Symbol:
            return expr.name in self.real_names or bool(expr.is_real)
        if expr.is_number:
            return bool(expr.is_real)
        if isinstance(expr, (sp.Add, sp.Mul)):
            return all(self.is_real(a) for a in expr.args)
        if isinstance(expr, sp.Pow):
            return self.is_real(expr.base) and bool(expr.exp.is_integer)
        if isinstance(expr, (sp.re, sp.im, sp.Abs)):
            return True
        if isinstance(expr, sp.Function) and type(expr).__name__ in ("exp", "sin", "cos", "tan", "sinh", "cosh", "tanh", "atan", "sign", "atan2"):
            return all(self.is_real(a) for a in expr.args)
        return False

    # -- sums and products ---------------------------------------------------
    def _print_Add(self, expr, order=None) -> str:
        """Sums with the real terms first (summed in float), then the complex ones.

        Negative terms are subtracted (binary ``-``); a unary minus, when every term
        is negative, goes on a real term if there is one.
        """
        terms = sorted(expr.args, key=sp.default_sort_key)
        real = [t for t in terms if self.is_real(t)]
        cplx = [t for t in terms if not self.is_real(t)]
        if real and cplx:
            head = self._signed_sum(real)
            text = f"({head})" if len(real) > 1 else head
            for t in cplx:
                text += self._signed_term(t)
            return text
        return self._signed_sum(terms)

    def _signed_term(self, t: sp.Expr) -> str:
        level = PRECEDENCE["Add"]
        if t.could_extract_minus_sign():
            return " - " + self.parenthesize(-t, level, strict=False)
        return " + " + self.parenthesize(t, level)

    def _signed_sum(self, terms: list) -> str:
        pos = [t for t in terms if not t.could_extract_minus_sign()]
        neg = [t for t in terms if t.could_extract_minus_sign()]
        if pos:
            text = self.parenthesize(pos[0], PRECEDENCE["Add"])
            rest = pos[1:] + neg
        else:
            neg.sort(key=lambda t: not self.is_real(t))
            text = "-" + self.parenthesize(-neg[0], PRECEDENCE["Mul"], strict=False)
            rest = neg[1:]
        for t in rest:
            text += self._signed_term(t)
        return text

    def _print_Mul(self, expr) -> str:
        """Products in evaluation order: ``(coefficient*real factors)*complex factors*constant``.

        numpy evaluates ``a*b*c`` left to right, so a real coefficient or a sign is
        applied to the real factors first (float operations), the complex arrays are
        multiplied afterwards, and a complex numeric coefficient (``1j``, ``-0.5j``)
        is applied last, as a scalar. Negative powers become one division.
        """
        coeff, rest = expr.as_coeff_Mul()
        const: sp.Expr = sp.Integer(1)
        factors = []
        for f in sorted(sp.Mul.make_args(rest), key=sp.default_sort_key):
            if f.is_number:
                const = const * f
            else:
                factors.append(f)
        if const.is_real:
            coeff, const = coeff * const, sp.Integer(1)
        negative = bool(coeff.is_negative)
        if negative:
            coeff = -coeff

        def is_den(f: sp.Expr) -> bool:
            return isinstance(f, sp.Pow) and f.exp.is_number and bool(f.exp.is_negative)

        real = [f for f in factors if self.is_real(f)]
        cplx = [f for f in factors if not self.is_real(f)]
        if const != 1 and not real:  # no real factor to scale: one complex scalar (0.5j*G, not 0.5*G*1j)
            const = const * (-coeff if negative else coeff)
            coeff, negative = sp.Integer(1), False
        level = PRECEDENCE["Mul"]
        real_num = [self.parenthesize(f, level) for f in real if not is_den(f)]
        real_den = [self.parenthesize(1 / f, level, strict=False) for f in real if is_den(f)]
        cplx_num = [self.parenthesize(f, level) for f in cplx if not is_den(f)]
        cplx_den = [self.parenthesize(1 / f, level, strict=False) for f in cplx if is_den(f)]
        if coeff != 1:
            real_num.insert(0, self._print_number(coeff))
        head = ""
        if real_num or real_den:
            head = "*".join(real_num) or "1"
            if real_den:
                head += "/" + "/".join(real_den)
            if negative:
                head, negative = f"(-{head})" if (cplx_num or cplx_den or const != 1) else f"-{head}", False
            elif cplx_num and (real_den or len(real_num) > 1):
                head = f"({head})"
        items = ([head] if head else []) + cplx_num
        if const != 1:
            items.append(self._print_complex_number(const))
        text = "*".join(items) or "1"
        if cplx_den:
            text += "/" + "/".join(cplx_den)
        return f"-{text}" if negative else text

    def _print_number(self, x: sp.Expr) -> str:
        if x.is_Integer:
            return str(int(x))
        return repr(float(x))

    def _print_complex_number(self, z: sp.Expr) -> str:
        re, im = (float(v) for v in sp.sympify(z).as_real_imag())
        if re == 0.0:
            return f"{im!r}j" if im >= 0 else f"({im!r}j)"
        return f"complex({re!r}, {im!r})"

    def _print_Pow(self, expr, rational: bool = False) -> str:
        base, exp = expr.base, expr.exp
        b = self.parenthesize(base, PRECEDENCE["Pow"], strict=False)
        if exp.is_Integer:
            n = int(exp)
            if n < 0:
                return "1/" + self.parenthesize(base ** (-n), PRECEDENCE["Mul"], strict=False)
            if n == 2 or n > 8:
                return f"{b}**{n}"
            # small powers as products (numpy's generic power is slow for complex)
            return "(" + "*".join([b] * n) + ")" if n > 1 else self._print(base)
        if exp == sp.S.Half:
            return f"np.sqrt({self._print(base)})"
        if exp == -sp.S.Half:
            return f"1/np.sqrt({self._print(base)})"
        e = self.parenthesize(exp, PRECEDENCE["Pow"], strict=False)
        return f"{b}**{e}"

    def _print_ComplexInverse(self, expr) -> str:
        re, im, *r = expr.args
        extra = f", {self._print(r[0])}" if r else ""
        return f"_inverse({self._print(re)}, {self._print(-im)}{extra})"

    def _print_ScaledComplex(self, expr) -> str:
        re, im, scale = (self._print(a) for a in expr.args)
        return f"_inverse({re}, {im}, {scale})"

    def _print_conjugate(self, expr) -> str:
        return f"np.conjugate({self._print(expr.args[0])})"

    def _print_re(self, expr) -> str:
        return f"np.real({self._print(expr.args[0])})"

    def _print_im(self, expr) -> str:
        return f"np.imag({self._print(expr.args[0])})"
