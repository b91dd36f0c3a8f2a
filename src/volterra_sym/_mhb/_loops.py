"""The balance kernels of :mod:`._kernel` as explicit loops, for numba (``numba.njit``).

Same arguments, layout and numbers as :mod:`._kernel` (the structure and ``theta`` arrays are
described there); written with loops and 1-d slices only, so that numba compiles them into one
pass without temporary arrays per factor. Standalone (numpy only, no other name of the package):
the code generator copies these functions verbatim into ``generated/numba/balance/<name>.py``
under ``numba.njit``; the library compiles them itself when numba is installed
(:func:`compiled`), and they also run, slowly, as plain Python.
"""

from __future__ import annotations

import types

import numpy as np

__all__ = ["loop_evaluate", "loop_hill", "compiled"]


def loop_convolve(a, b):
    """Full convolution of two complex 1-d arrays."""
    out = np.zeros(len(a) + len(b) - 1, dtype=np.complex128)
    for i in range(len(a)):
        ai = a[i]
        for k in range(len(b)):
            out[i + k] += ai * b[k]
    return out


def loop_centred(Q, K):
    """Coefficients of the centred spectrum ``Q`` at offsets ``-K..K`` (zero-padded or cut)."""
    c = (len(Q) - 1) // 2
    out = np.zeros(2 * K + 1, dtype=np.complex128)
    for i in range(2 * K + 1):
        k = c - K + i
        if 0 <= k < len(Q):
            out[i] = Q[k]
    return out


def loop_setup(x, theta, H):
    """``Y(m)``, ``s = j m Omega`` and the unit input spectrum, ``m = -H..H``."""
    N = 2 * H + 1
    Y = np.empty(N, dtype=np.complex128)
    s = np.empty(N, dtype=np.complex128)
    unit = np.zeros(N, dtype=np.complex128)
    Y[H] = x[0]
    for k in range(1, H + 1):
        Y[H + k] = x[2 * k - 1] + 1j * x[2 * k]
        Y[H - k] = x[2 * k - 1] - 1j * x[2 * k]
    for i in range(N):
        s[i] = 1j * theta[-2] * (i - H)
    unit[H + 1] = -0.5j
    unit[H - 1] = 0.5j
    return Y, s, unit


def loop_products(Y, s, unit, theta, H, structure, operators):
    """``P`` and ``G`` of :func:`._kernel.kernel_products`."""
    nL, nB, y_ptr, y_ord, u_ptr, u_ord = structure
    N, J = 2 * H + 1, len(y_ptr) - 1
    dmax = 0
    for v in y_ord:
        dmax = max(dmax, v)
    P = np.zeros((J, N), dtype=np.complex128)
    G = np.zeros((dmax + 1 if operators else 0, N, N), dtype=np.complex128)
    for j in range(J):
        y0, y1 = y_ptr[j], y_ptr[j + 1]
        rest = np.ones(1, dtype=np.complex128)
        for e in u_ord[u_ptr[j]:u_ptr[j + 1]]:
            rest = loop_convolve(rest, s**e * unit)
        if y1 == y0:
            P[j] = loop_centred(rest, H)
            continue
        weight = theta[nL + nB + j] * theta[-1] ** (u_ptr[j + 1] - u_ptr[j])
        for i in range(y0, y1):
            d = y_ord[i]
            if i > y0 and (d == y_ord[i - 1] or not operators):
                continue
            Q = rest
            for k in range(y0, y1):
                if k != i:
                    Q = loop_convolve(Q, s ** y_ord[k] * Y)
            if i == y0:
                P[j] = loop_centred(loop_convolve(Q, s**d * Y), H)
            if operators:
                r = 0
                for k in range(y0, y1):
                    if y_ord[k] == d:
                        r += 1
                Qc = loop_centred(Q, 2 * H)
                w = weight * r
                for a in range(N):
                    for b in range(N):
                        G[d, a, b] += w * Qc[2 * H + a - b]
    return P, G


def loop_real_jacobian(Jc, H, out):
    """:func:`._kernel.real_jacobian_rows` into ``out``."""
    for k in range(H + 1):
        row = H + k
        c0 = Jc[row, H]
        if k == 0:
            out[0, 0] = c0.real
        else:
            out[2 * k - 1, 0], out[2 * k, 0] = c0.real, c0.imag
        for n in range(1, H + 1):
            plus, minus = Jc[row, H + n], Jc[row, H - n]
            a, b = plus + minus, 1j * (plus - minus)
            if k == 0:
                out[0, 2 * n - 1], out[0, 2 * n] = a.real, b.real
            else:
                out[2 * k - 1, 2 * n - 1], out[2 * k - 1, 2 * n] = a.real, b.real
                out[2 * k, 2 * n - 1], out[2 * k, 2 * n] = a.imag, b.imag


def loop_real_rows(R, H, out):
    """:func:`._kernel.real_rows` of a two-sided 1-d ``R`` into ``out``."""
    out[0] = R[H].real
    for k in range(1, H + 1):
        out[2 * k - 1], out[2 * k] = R[H + k].real, R[H + k].imag


def loop_linear(s, theta, nL, nB):
    """``L(s)``, ``B(s)``, ``s L'(s)`` and ``s B'(s)`` at each ``s``."""
    N = len(s)
    Lv = np.zeros(N, dtype=np.complex128)
    Bv = np.zeros(N, dtype=np.complex128)
    dL = np.zeros(N, dtype=np.complex128)
    dB = np.zeros(N, dtype=np.complex128)
    for m in range(N):
        for i in range(nL):
            Lv[m] += theta[i] * s[m] ** i
            dL[m] += theta[i] * i * s[m] ** i
        for i in range(nB):
            Bv[m] += theta[nL + i] * s[m] ** i
            dB[m] += theta[nL + i] * i * s[m] ** i
    return Lv, Bv, dL, dB


def loop_dtheta(Y, s, unit, P, Bv, dL, dB, theta, H, structure):
    """``dR/dtheta`` of :func:`._kernel.kernel_evaluate` (real layout), shape ``(2H + 1, len(theta))``."""
    nL, nB, y_ptr, y_ord, u_ptr, u_ord = structure
    N, nt = 2 * H + 1, len(theta)
    Q0 = theta[-1]
    Dr = np.empty((N, nt))
    col = np.empty(N)
    Dom = dL * Y - Q0 * dB * unit
    DQ = -Bv * unit
    for i in range(nL):
        loop_real_rows(s**i * Y, H, col)
        Dr[:, i] = col
    for i in range(nB):
        loop_real_rows(-Q0 * s**i * unit, H, col)
        Dr[:, nL + i] = col
    for j in range(len(y_ptr) - 1):
        nu = u_ptr[j + 1] - u_ptr[j]
        deg = 0
        for k in range(y_ptr[j], y_ptr[j + 1]):
            deg += y_ord[k]
        for k in range(u_ptr[j], u_ptr[j + 1]):
            deg += u_ord[k]
        c = theta[nL + nB + j]
        loop_real_rows(Q0**nu * P[j], H, col)
        Dr[:, nL + nB + j] = col
        Dom += (c * Q0**nu * deg) * P[j]
        if nu > 0:
            DQ += (c * nu * Q0 ** (nu - 1)) * P[j]
    loop_real_rows(Dom / theta[-2], H, col)
    Dr[:, nt - 2] = col
    loop_real_rows(DQ, H, col)
    Dr[:, nt - 1] = col
    return Dr


def loop_evaluate(x, theta, H, structure, jacobian, dtheta):
    """``(R, J, D)`` of :func:`._kernel.kernel_evaluate`, by loops."""
    nL, nB, y_ptr, y_ord, u_ptr, u_ord = structure
    N, J = 2 * H + 1, len(y_ptr) - 1
    Q0 = theta[-1]
    Y, s, unit = loop_setup(x, theta, H)
    P, G = loop_products(Y, s, unit, theta, H, structure, jacobian)
    Lv, Bv, dL, dB = loop_linear(s, theta, nL, nB)
    R = Lv * Y - Q0 * Bv * unit
    for j in range(J):
        R += theta[nL + nB + j] * Q0 ** (u_ptr[j + 1] - u_ptr[j]) * P[j]
    Rr = np.empty(N)
    loop_real_rows(R, H, Rr)
    Jr = np.empty((N if jacobian else 0, N))
    if jacobian:
        Jc = np.zeros((N, N), dtype=np.complex128)
        for m in range(N):
            Jc[m, m] = Lv[m]
        for d in range(G.shape[0]):
            for n in range(N):
                sd = s[n] ** d
                for m in range(N):
                    Jc[m, n] += G[d, m, n] * sd
        loop_real_jacobian(Jc, H, Jr)
    if dtheta:
        return Rr, Jr, loop_dtheta(Y, s, unit, P, Bv, dL, dB, theta, H, structure)
    return Rr, Jr, np.empty((0, len(theta)))


def loop_hill(x, theta, H, structure):
    """The Hill matrices of :func:`._kernel.kernel_hill`, by loops."""
    nL = structure[0]
    N = 2 * H + 1
    Y, s, unit = loop_setup(x, theta, H)
    G = loop_products(Y, s, unit, theta, H, structure, True)[1]
    A = np.empty((nL, N, N))
    for r in range(nL):
        Ar = np.zeros((N, N), dtype=np.complex128)
        for i in range(r, nL):
            b = 1
            for q in range(r):
                b = b * (i - q) // (q + 1)
            for m in range(N):
                Ar[m, m] += theta[i] * b * s[m] ** (i - r)
        for d in range(r, G.shape[0]):
            b = 1
            for q in range(r):
                b = b * (d - q) // (q + 1)
            for n in range(N):
                f = b * s[n] ** (d - r)
                for m in range(N):
                    Ar[m, n] += G[d, m, n] * f
        loop_real_jacobian(Ar, H, A[r])
    return A


#: The functions of this module in dependency order (what the code generator copies).
LOOP_FUNCTIONS = ("loop_convolve", "loop_centred", "loop_setup", "loop_products", "loop_real_jacobian",
                  "loop_real_rows", "loop_linear", "loop_dtheta", "loop_evaluate", "loop_hill")

_COMPILED: dict = {}


def compiled():
    """``(evaluate, hill)`` compiled with ``numba.njit(cache=True)``, or None without numba.

    Each function is compiled as a copy bound to a namespace of compiled functions (numba
    resolves the callees there), so the plain-Python functions of this module stay as they are.
    """
    if "kernels" not in _COMPILED:
        try:
            import numba
        except ImportError:
            _COMPILED["kernels"] = None
        else:
            space = {"np": np, "__name__": __name__}
            for name in LOOP_FUNCTIONS:
                fn = globals()[name]
                space[name] = numba.njit(cache=True)(types.FunctionType(fn.__code__, space, name))
            _COMPILED["kernels"] = (space["loop_evaluate"], space["loop_hill"])
    return _COMPILED["kernels"]
