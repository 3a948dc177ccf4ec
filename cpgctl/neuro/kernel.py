"""The controller step compiled (numba): protocol §4 steps 2-4, eq. (1)-(10), as three loops over the
members of a batch, bit for bit the numpy path of ``cpgctl.neuro.controller`` (which uses it by default where it
covers a controller's options: ``controller.compiled_kernel``, ``kernel_covers``).

Bit identity holds because every loop repeats the numpy path's floating-point operations in its order:

- ``rbf.sq_norm`` (einsum over D = 4, numpy's two-lane SIMD sum): (d0^2 + d2^2) + (d1^2 + d3^2);
- the motor input c, eq. (2) (einsum over i): a running sum from 0, i = 0..17, without FMA;
- ``matsuoka.derivative``'s matrix product [y, h(y)] @ K (OpenBLAS dgemm): a running fused multiply-add
  from 0 over the 8 rows of K (``fma`` below, llvm.fma); everything else elementwise in numpy's order,
  without contraction (numba's default: no fastmath);
- the RBF activation exp(-eps |y - m|^2) stays one numpy call (numpy's own SIMD exp on this CPU differs
  from libm's in the last bit), between the first two loops: a step is two calls, ``rbf_exponent`` and then,
  after the exp, ``phase_euler`` (the other two loops).

``controller.kernel_agrees`` checks this once per process before the kernel is used (a CPU or BLAS that
rounds otherwise sends every controller to numpy); tests/test_kernel.py compares both paths' logs of
closed-loop trainings. The functions carry explicit signatures (C order for the controller's own arrays,
any layout, read only, for the caller's) and ``cache=True``: compiled once per installation, then loaded.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit
from numba.core import types
from numba.extending import intrinsic

from cpgctl.neuro import layout

# The layout the loops are compiled with, written out here (numba's cache is keyed on this file alone, so
# it must not read another module's constants) and checked against cpgctl.neuro.layout's on import: a
# layout changed there makes the import fail and every controller take the numpy path (test_kernel fails).
N_SENS, N_MOT = 18, 12
N_CPG, N_RBF = N_SENS + N_MOT, N_SENS * N_MOT + 2 * N_MOT
X0, C0, Y0, A0, PHASE0, NU0, P0 = 0, 18, 30, 150, 390, 402, 414  # record row: x, c, y, a_rbf, a, nu, p
MOTOR0 = A0 + N_SENS * N_MOT  # the motor RBF activations a_e, a_f (interleaved) in a record row
CPG_OF = np.concatenate([np.repeat(np.arange(N_SENS), N_MOT), N_SENS + np.repeat(np.arange(N_MOT), 2)])
TARGET_OF = np.concatenate([np.tile(np.arange(N_MOT), N_SENS), np.arange(2 * N_MOT).reshape(2, N_MOT).T.ravel()])
if ((N_SENS, N_MOT, N_RBF) != (layout.N_SENS, layout.N_MOT, layout.N_RBF)
        or [X0, C0, Y0, A0, PHASE0, NU0, P0] != [layout.RECORD[k][0] for k in ("x", "c", "y", "a_rbf", "a", "nu", "p")]
        or not np.array_equal(CPG_OF, layout.RBF_CPG) or not np.array_equal(TARGET_OF, layout.RBF_TARGET)):
    raise ImportError("cpgctl.neuro.kernel: the controller's record layout or RBF routing changed; update the kernel")
MODULATION = ("sigma_e", "sigma_f", "kappa", "search", "theta1", "theta2", "p_rest", "gain", "stance", "cut")
"""Rows of the (B, 10, 12) modulation constants ``phase_velocity`` and ``euler_step`` read."""
SIGMA_E, SIGMA_F, KAPPA, SEARCH, THETA1, THETA2, P_REST, GAIN, STANCE, CUT = range(10)
THRESHOLDED, PEAKED, SEARCHING, REFLEX = 1, 2, 4, 8
"""Bits of ``phase_velocity``'s options: activation threshold, peak threshold kappa, search level rho, the
coxa stance reflex (``modulation.stance_reflex``: stance_retract rho_c, protract_cut c)."""


@intrinsic
def fma(typingctx, a, b, c):
    """a * b + c rounded once (llvm.fma.f64), as OpenBLAS's dgemm micro-kernels accumulate."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


@njit("float64(float64)", cache=True, inline="always")
def relu(q):
    """h(q) = max(q, 0) as np.maximum: NaN stays NaN."""
    return 0.0 if q < 0.0 else q


# the caller's sensors, targets and learning rates: any layout, read only; the controller's own arrays: C order
A, A2 = (types.Array(types.float64, n, "A", readonly=True) for n in (1, 2))
C1, C2, C3 = (types.Array(types.float64, n, "C") for n in (1, 2, 3))


@njit(types.void(A2, C3, C3, C2, C2, C2, C3), cache=True)
def rbf_exponent(x, y, m, p, rec, neg_eps, diff):
    """Record x (B, 18), y (B, 30, 4), p (B, 12) into rec (B, RECORD_SIZE); diff = y - m (B, 240, 4) of
    every RBF neuron and its exponent -eps |y - m|^2 into the record's activations (Sec. IV)."""
    for b in range(y.shape[0]):
        for i in range(N_SENS):
            rec[b, X0 + i] = x[b, i]
        for n in range(N_CPG):
            for q in range(4):
                rec[b, Y0 + 4 * n + q] = y[b, n, q]
        for j in range(N_MOT):
            rec[b, P0 + j] = p[b, j]
        for r in range(N_RBF):
            cpg = CPG_OF[r]
            d0 = y[b, cpg, 0] - m[b, r, 0]
            d1 = y[b, cpg, 1] - m[b, r, 1]
            d2 = y[b, cpg, 2] - m[b, r, 2]
            d3 = y[b, cpg, 3] - m[b, r, 3]
            diff[b, r, 0], diff[b, r, 1], diff[b, r, 2], diff[b, r, 3] = d0, d1, d2, d3
            rec[b, A0 + r] = ((d0 * d0 + d2 * d2) + (d1 * d1 + d3 * d3)) * neg_eps[b, r]


@njit(types.void(C2, C2, C3, C1, C3, types.int64), cache=True)
def phase_velocity(rec, p, w, theta, mod, options):
    """From the activations in rec: the motor input c, eq. (2), the phase control a, eq. (4)-(5), and the
    velocity nu, eq. (6), into rec. w (B, 18, 12) routing, theta (B,) activation thresholds, mod (B, 10, 12)
    the ``MODULATION`` constants; ``options``: the bits of the options some member uses."""
    for b in range(w.shape[0]):
        for j in range(N_MOT):
            c = 0.0
            for i in range(N_SENS):
                a = rec[b, A0 + N_MOT * i + j]
                if options & THRESHOLDED:  # h(a - theta) / (1 - theta)
                    a = relu(a - theta[b]) / (1.0 - theta[b])
                c = c + w[b, i, j] * a
            rec[b, C0 + j] = c
        for j in range(N_MOT):
            a_e, a_f = rec[b, MOTOR0 + 2 * j], rec[b, MOTOR0 + 2 * j + 1]
            if options & PEAKED:  # modulation.peak
                a_e = relu(a_e - mod[b, KAPPA, j]) / (1.0 - mod[b, KAPPA, j])
                a_f = relu(a_f - mod[b, KAPPA, j]) / (1.0 - mod[b, KAPPA, j])
            if options & REFLEX and j < 6:  # modulation.stance_reflex: max(a^e, rho_c x_touch), h(a^f - c x_touch)
                touch = rec[b, X0 + j]
                held = mod[b, STANCE, j] * touch
                if not (a_e != a_e or a_e > held):  # np.maximum(a_e, held): NaN stays, a tie gives held
                    a_e = held
                a_f = relu(a_f - mod[b, CUT, j] * touch)
            ext = a_e
            if j >= 6:  # femur: h(a^e - x_touch), or h(max(a^e, rho) - x_touch)
                if options & SEARCHING and ext < mod[b, SEARCH, j]:
                    ext = mod[b, SEARCH, j]
                ext = relu(ext - rec[b, X0 + j - 6])
            a = ext * mod[b, SIGMA_E, j] + a_f * mod[b, SIGMA_F, j]
            rec[b, PHASE0 + j] = a
            off = mod[b, P_REST, j] - p[b, j]
            damp = abs(off) * mod[b, THETA1, j]
            if damp > 1.0:
                damp = 1.0
            rec[b, NU0 + j] = a * (1.0 - damp) + off * mod[b, THETA2, j]


@njit(types.void(C3, C3, C2, C3, A2, A2, A, C2, C3, C3, C1, C3), cache=True)
def euler_step(y, m, p, diff, d_e, d_f, eta, rec, kb, coupling, dt, mod):
    """protocol §4 step 4 in place: the weights by eq. (1) (all members when some eta (B,) is not 0, as the
    numpy path), the 30 CPGs by eq. (7)-(10) and p by p + G nu. diff = y - m from ``rbf_exponent``; kb
    (B, 9, 4): K (8 rows, see ``matsuoka._coefficients``) then the bias; coupling (B, 2, 30): lambda1 and
    lambda2 / gamma per CPG; dt (B,); mod (B, 10, 12) the ``MODULATION`` constants."""
    learn = False
    for b in range(y.shape[0]):
        if eta[b] != 0.0:
            learn = True
    for b in range(y.shape[0]):
        if learn:
            rate = dt[b] * eta[b]
            for r in range(N_RBF):
                t = TARGET_OF[r]
                rd = (d_e[b, t] if t < N_MOT else d_f[b, t - N_MOT]) * rate
                for q in range(4):
                    m[b, r, q] += diff[b, r, q] * rd
        for n in range(N_CPG):
            y0, y1, y2, y3 = y[b, n, 0], y[b, n, 1], y[b, n, 2], y[b, n, 3]
            h0, h1, h2, h3 = relu(y0), relu(y1), relu(y2), relu(y3)
            drive = relu(rec[b, X0 + n] - coupling[b, 0, n]) * coupling[b, 1, n]  # inputs x then c: adjacent
            for q in range(4):
                s = fma(y0, kb[b, 0, q], 0.0)
                s = fma(y1, kb[b, 1, q], s)
                s = fma(y2, kb[b, 2, q], s)
                s = fma(y3, kb[b, 3, q], s)
                s = fma(h0, kb[b, 4, q], s)
                s = fma(h1, kb[b, 5, q], s)
                s = fma(h2, kb[b, 6, q], s)
                s = fma(h3, kb[b, 7, q], s)
                s = s + kb[b, 8, q]
                if q == 1:
                    s = s + drive
                y[b, n, q] += s * dt[b]
        for j in range(N_MOT):
            p[b, j] += mod[b, GAIN, j] * rec[b, NU0 + j]


@njit(types.void(C2, C2, C3, C1, C3, types.int64, C3, C3, C3, A2, A2, A, C3, C3, C1), cache=True)
def phase_euler(rec, p, w, theta, mod, options, y, m, diff, d_e, d_f, eta, kb, coupling, dt):
    """``phase_velocity`` then ``euler_step``: the rest of a step after the activations' exp, in one call."""
    phase_velocity(rec, p, w, theta, mod, options)
    euler_step(y, m, p, diff, d_e, d_f, eta, rec, kb, coupling, dt, mod)
