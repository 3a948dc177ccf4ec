"""The four-layer trainable phase controller (Sec. IV-A, Fig. 1a; eq. 1-3, 4-6; protocol §4).

Layers: sensory CPG (18) -> sensory RBF (18 x 12) -> motor CPG (12) -> motor RBF (12 e + 12 f),
then the phase control modulation into commanded joint angles p (degrees). The architecture
is only the routing matrix W (see ``routing``); there is no per-architecture branch here.

A controller holds B members (B = 1 is a single run) with the batch axis first. Members may differ
in every parameter (network, routing, calibration); each member's arithmetic is the same as alone:
every operation is elementwise or a reduction inside one member, never across the batch.

The numpy code below is the reference; where it covers a controller, the same step runs compiled
(``cpgctl.neuro.kernel``, bit for bit this arithmetic; ``compiled_kernel`` and ``kernel_covers`` decide).
"""

from __future__ import annotations

import logging
from dataclasses import MISSING, dataclass, fields
from functools import lru_cache

import numpy as np

from cpgctl import compiled
from cpgctl.neuro.adaptation import Adaptation
from cpgctl.config import NetworkConfig, RunConfig
from cpgctl.neuro.grossberg import grossberg_update
from cpgctl.neuro.matsuoka import Coefficients, derivative
from cpgctl.neuro.modulation import Modulation, phase_control, velocity
from cpgctl.neuro.rbf import sq_norm
from cpgctl.neuro.routing import routing_matrix

from cpgctl.neuro.layout import N_MOT, N_RBF, N_SENS, RBF_CPG, RBF_TARGET, RECORD, RECORD_SIZE, record_field  # noqa: F401


@dataclass
class ControllerState:
    """Everything that evolves: CPG states, RBF weights and the commanded angles; a batch carries
    a leading axis B on every array."""

    y_sens: np.ndarray  # (18, 4) sensory CPGs (u1, u2, v1, v2)
    m_sens: np.ndarray  # (18, 12, 4) sensory RBF weights m^sens_{i,j}
    y_mot: np.ndarray  # (12, 4) motor CPGs
    m_mot: np.ndarray  # (12, 2, 4) motor RBF weights: [..., 0, :] extensor m^e, [..., 1, :] flexor m^f
    p: np.ndarray  # (12,) commanded angles, degrees

    @property
    def m_e(self) -> np.ndarray:
        """(12, 4) extensor RBF weights m^e_j."""
        return self.m_mot[..., 0, :]

    @property
    def m_f(self) -> np.ndarray:
        """(12, 4) flexor RBF weights m^f_j."""
        return self.m_mot[..., 1, :]

    def copy(self) -> "ControllerState":
        return ControllerState(**{f.name: getattr(self, f.name).copy() for f in fields(self)})

    def member(self, b: int) -> "ControllerState":
        """Member b of a batched state (views)."""
        return ControllerState(**{f.name: getattr(self, f.name)[b] for f in fields(self)})


@dataclass
class StepRecord:
    """Values of one step t of every member (B, ...), all computed from the states at the start of step
    t (protocol §4). Views of the controller's record buffer: valid until its next step."""

    x: np.ndarray  # (B, 18) sensors
    y_sens: np.ndarray  # (B, 18, 4)
    a_sens: np.ndarray  # (B, 18, 12) sensory RBF activations
    c: np.ndarray  # (B, 12) motor CPG input, eq. (2)
    y_mot: np.ndarray  # (B, 12, 4)
    a_e: np.ndarray  # (B, 12)
    a_f: np.ndarray  # (B, 12)
    a: np.ndarray  # (B, 12) combined phase control, eq. (4)-(5)
    nu: np.ndarray  # (B, 12) velocity, eq. (6)
    p: np.ndarray  # (B, 12) commanded angle p[t], degrees


def initial_state(net: NetworkConfig, modulation: Modulation, rng: np.random.Generator) -> ControllerState:
    """CPG states near the origin and random RBF weights (seeded); p at the resting pose."""
    s, w = net.init_state_scale, net.init_weight_scale
    return ControllerState(
        y_sens=rng.uniform(-s, s, (18, 4)),
        m_sens=rng.uniform(-w, w, (18, 12, 4)),
        y_mot=rng.uniform(-s, s, (12, 4)),
        m_mot=np.stack([rng.uniform(-w, w, (12, 4)), rng.uniform(-w, w, (12, 4))], axis=1),
        p=modulation.p_rest.copy(),
    )


def layer_coupling(net: NetworkConfig) -> tuple[np.ndarray, np.ndarray] | None:
    """Per-row (lambda1, lambda2), each (30,): 18 sensory then 12 motor CPGs, the layers'
    ``sensory_coupling`` / ``motor_coupling`` over the shared ``matsuoka`` values; None when both
    layers use the shared set (the paper's default: then nothing changes, bit for bit)."""
    shared = net.matsuoka
    layers = [(net.sensory_coupling, N_SENS), (net.motor_coupling, N_MOT)]
    if all(c.lambda1 is None and c.lambda2 is None for c, _ in layers):
        return None
    lam1 = np.concatenate([np.full(n, shared.lambda1 if c.lambda1 is None else c.lambda1) for c, n in layers])
    lam2 = np.concatenate([np.full(n, shared.lambda2 if c.lambda2 is None else c.lambda2) for c, n in layers])
    return lam1, lam2


KERNEL_MODULATION = ("sigma_e", "sigma_f", "gain", "p_rest", "theta1", "theta2", "kappa", "search", "stance", "cut")
"""The Modulation fields the compiled kernel (cpgctl.neuro.kernel) computes with; any other must be at its default."""


def kernel_covers(mod: Modulation) -> bool:
    """Every Modulation option outside ``KERNEL_MODULATION`` holds its default value (so that options added
    later, which the kernel does not know, send a controller to the numpy path)."""
    kind = type(mod)
    required = [f.name for f in fields(kind) if f.default is MISSING and f.default_factory is MISSING]
    if not set(required) <= set(KERNEL_MODULATION):  # a required constant the kernel does not know
        return False
    default = kind(**{name: getattr(mod, name) for name in required})
    return all(np.array_equal(getattr(mod, f.name), getattr(default, f.name))
               for f in fields(kind) if f.name not in KERNEL_MODULATION)


COMPILED, NUMPY = "compiled", "numpy"
"""The two controller paths a log's ``controller_path`` attribute names (``controller_path_reason`` says why)."""

log = logging.getLogger("cpgctl")


def compiled_kernel():
    """The module cpgctl.neuro.kernel once it reproduced the numpy path bit for bit on this machine (a short
    closed check, once per process), else None (numba missing, or a CPU, numpy or BLAS whose rounding it
    does not repeat): then every controller takes the numpy path. ``CPGCTL_KERNEL=off`` in the environment
    turns it off (to compare the paths), and the loop's compiled copies with it (``cpgctl.compiled``)."""
    return kernel_status()[0]


def kernel_status():
    """(the kernel module or None, why): the reason a log records as ``controller_path_reason``."""
    if compiled.off():
        return None, "CPGCTL_KERNEL=off in the environment"
    return _checked_kernel()


@lru_cache(maxsize=1)
def _checked_kernel():
    try:
        from cpgctl.neuro import kernel
    except ImportError as err:
        return None, f"the compiled kernel cannot be imported ({' '.join(str(err).split()) or type(err).__name__})"
    difference = kernel_difference(kernel)
    if difference is not None:
        # one line, once per process: the run goes on, bit for bit as before, on the slower numpy path
        log.warning(f"warning: the compiled controller step is off (numpy, about 5x slower): its self-check on "
                    f"this CPU differs from numpy at {difference}")
        return None, f"self-check failed on this CPU: {difference}"
    return kernel, "self-check passed: bit for bit the numpy path on this CPU"


def kernel_agrees(kernel, steps: int = 100) -> bool:
    """The self-check (:func:`kernel_difference`) finds no difference."""
    return kernel_difference(kernel, steps) is None


def kernel_difference(kernel, steps: int = 100) -> str | None:
    """The default member, and one with every option the kernel covers switched on, stepped by both paths
    on random sensors and targets: None when every record and state is equal, else the first differing
    value (``'step 3 of the member with options on: y[0, 5, 1] = 0.1 (numpy), 0.10000000000000002 (compiled)'``)."""
    from cpgctl.config import load_run
    base = load_run()
    mod = base.modulation.model_copy(update={
        "kappa": base.modulation.kappa.model_copy(update={"coxa": 0.3, "femur": 0.2}), "search": 0.1,
        "theta2_coxa": 0.02, "stance_retract": {1: 0.5, 4: 0.3}, "protract_cut": 0.7})
    net = base.network.model_copy(update={"activation_threshold": 0.1, "motor_coupling": base.network.motor_coupling
                                          .model_copy(update={"lambda1": 0.2})})
    rng = np.random.default_rng(0)
    for member, run in (("default member", base),
                        ("member with options on", base.model_copy(update={"modulation": mod, "network": net}))):
        ref, ker = (PhaseController.from_run(run, kernel=False) for _ in range(2))
        ker._compile(kernel)
        with np.errstate(all="ignore"):
            for step in range(steps):
                x = (rng.random((1, 18)) < 0.5) * rng.random((1, 18))
                d = (rng.random((1, 24)) < 0.3).astype(float)
                ref.step(x, d[:, :12], d[:, 12:], 1.0)
                ker.step(x, d[:, :12], d[:, 12:], 1.0)
                for name in ("rec", "y", "m", "p"):
                    a, b = getattr(ref, name), getattr(ker, name)
                    if not np.array_equal(a, b, equal_nan=True):
                        at = tuple(int(i) for i in np.argwhere(~((a == b) | (np.isnan(a) & np.isnan(b))))[0])
                        return (f"step {step} of the {member}: {name}[{', '.join(map(str, at))}] = "
                                f"{a[at]!r} (numpy), {b[at]!r} (compiled)")
    return None


class PhaseController:
    """Holds the state of B members and applies one network step of protocol §4 (steps 2-4) to all.

    ``PhaseController(net, w, modulation, state)`` is one member (B = 1); :meth:`stack` joins members.
    The state lives in three arrays, y (B, 30, 4) (18 sensory then 12 motor CPGs), m (B, 240, 4) (the
    RBF weights, see ``RBF_CPG``) and p (B, 12); ``state`` is a ControllerState of views of them.
    """

    def __init__(self, net: NetworkConfig | list[NetworkConfig], w: np.ndarray, modulation: Modulation,
                 state: ControllerState, omega: np.ndarray | None = None, kernel: bool | None = None):
        """``omega`` (B,): the start frequency factors of members with frequency adaptation (default their
        ``adaptation.start`` at the tuned period; ``from_run`` gives the gait's); ``adaptation`` is None when no member adapts (the paper's path).

        ``kernel``: None (default) steps with the compiled kernel (cpgctl.neuro.kernel, bit for bit the numpy
        path) when it covers every member's options and passed its check on this machine, else numpy;
        False: numpy always. ``compiled`` says which path this controller takes.
        """
        self.nets = [net] if isinstance(net, NetworkConfig) else list(net)
        self.w = np.asarray(w, float).reshape(-1, N_SENS, N_MOT)
        self.modulation = Modulation.stack([modulation]) if np.ndim(modulation.theta1) == 0 else modulation
        b = len(self.nets)
        self.y = np.empty((b, 30, 4))
        self.m = np.empty((b, N_RBF, 4))
        self.p = np.empty((b, 12))
        self.state = ControllerState(
            y_sens=self.y[:, :N_SENS], m_sens=self.m[:, :216].reshape(b, 18, 12, 4), y_mot=self.y[:, N_SENS:],
            m_mot=self.m[:, 216:].reshape(b, 12, 2, 4), p=self.p,
        )
        for f in fields(state):
            getattr(self.state, f.name)[...] = getattr(state, f.name)
        self.coef = Coefficients([n.matsuoka for n in self.nets], [layer_coupling(n) for n in self.nets])
        theta = np.array([n.activation_threshold for n in self.nets])
        self._theta = theta[:, None, None] if theta.any() else None  # per-activation threshold (beyond eq. 2)
        self.dt = np.array([n.dt for n in self.nets])
        self.neg_eps = np.array([[-n.eps_sensory] * 216 + [-n.eps_motor] * 24 for n in self.nets])
        self.rec = np.zeros((b, RECORD_SIZE))
        self.record = StepRecord(**{name: record_field(self.rec, name) for name in
                                    ("x", "y_sens", "a_sens", "c", "y_mot", "a_e", "a_f", "a", "nu", "p")})
        self._x, self._c, self._y = (record_field(self.rec, n) for n in ("x", "c", "y"))
        self._inputs = self.rec[:, 0:30]  # x then c: the inputs of the 30 CPGs
        self._a = record_field(self.rec, "a_rbf")
        self._diff = np.empty((b, N_RBF, 4))
        self._dy = np.empty((b, 30, 4))
        self._yh = np.empty((b, 30, 8))
        self._d = np.empty((b, 24))
        self._d_rbf = np.empty((b, N_RBF))
        self.adaptation = Adaptation(self.nets, omega) if any(n.adaptation.enabled for n in self.nets) else None
        self._kernel, self.kernel_option = None, kernel
        if kernel is False:
            self.path_reason = "numpy asked for (kernel=False: this controller or a member of its batch)"
        elif self.adaptation is not None:
            self.path_reason = "frequency adaptation: the compiled kernel does not cover it"
        elif not kernel_covers(self.modulation):
            self.path_reason = "a modulation option the compiled kernel does not cover"
        else:
            compiled, self.path_reason = kernel_status()
            if compiled is not None:
                self._compile(compiled)

    @property
    def compiled(self) -> bool:
        """This controller steps with the compiled kernel (else with numpy)."""
        return self._kernel is not None

    @property
    def path(self) -> tuple[str, str]:
        """(``COMPILED`` or ``NUMPY``, why): which path :meth:`step` takes, as a log records it."""
        return (COMPILED if self.compiled else NUMPY), self.path_reason

    def _compile(self, kernel) -> None:
        """Step with ``kernel`` from now on: the constant arrays its loops read, (B, ...) each, made once."""
        b, mod, coef = self.batch, self.modulation, self.coef

        def per(name, n):
            return np.broadcast_to(np.asarray(getattr(mod, name), float), (b, n))

        theta = np.zeros(b) if self._theta is None else self._theta[:, 0, 0].copy()
        options = ((kernel.THRESHOLDED if self._theta is not None else 0) | (kernel.PEAKED if mod.kappa.any() else 0)
                   | (kernel.SEARCHING if mod.search.any() else 0)
                   | (kernel.REFLEX if mod.stance.any() or mod.cut.any() else 0))
        consts = np.stack([per(name, 12) for name in kernel.MODULATION], axis=1)  # (B, 10, 12)
        kb = np.concatenate([coef.k, coef.bias], axis=1)  # (B, 9, 4)
        coupling = np.stack([np.broadcast_to(coef.lambda1, (b, 30)), np.broadcast_to(coef.gain, (b, 30))], axis=1)
        self._kernel = kernel
        self._shape_x, self._shape_d, self._shape_eta = (b, N_SENS), (b, N_MOT), (b,)
        self._neg_eps = np.ascontiguousarray(self.neg_eps)
        self._k_phase = (np.ascontiguousarray(self.w), theta, consts, options)
        self._k_euler = (kb, coupling, np.array(self.dt, float))

    @property
    def batch(self) -> int:
        return len(self.nets)

    @property
    def net(self) -> NetworkConfig:
        """The network config of a single-member controller."""
        (net,) = self.nets
        return net

    @classmethod
    def from_run(cls, run: RunConfig, seed: int | None = None, kernel: bool | None = None) -> "PhaseController":
        seed = run.training.seed if seed is None else seed
        modulation = Modulation.from_config(run.modulation)
        state = initial_state(run.network, modulation, np.random.default_rng(seed))
        ad = run.network.adaptation
        omega = np.array([ad.start(run.gait.period)]) if ad.enabled else None
        return cls(run.network, routing_matrix(run.architecture), modulation, state, omega, kernel)

    @classmethod
    def stack(cls, members: list["PhaseController"]) -> "PhaseController":
        """One controller of all members' members, in order (their current states); numpy only when one of
        them was made numpy only (``kernel=False``) or is not covered by the kernel."""
        state = ControllerState(**{f.name: np.concatenate([getattr(c.state, f.name) for c in members])
                                   for f in fields(ControllerState)})
        mods = [c.modulation for c in members]
        modulation = Modulation(**{f.name: np.concatenate([getattr(m, f.name) for m in mods]) for f in fields(Modulation)})
        omega = np.concatenate([c.omega for c in members])
        kernel = False if any(c.kernel_option is False for c in members) else None
        return cls([n for c in members for n in c.nets], np.concatenate([c.w for c in members]), modulation, state,
                   omega, kernel)

    @property
    def omega(self) -> np.ndarray:
        """(B,) frequency factors (1 without adaptation), a copy."""
        return np.ones(self.batch) if self.adaptation is None else self.adaptation.omega.copy()

    def member_state(self, b: int) -> ControllerState:
        """A copy of member b's state (no batch axis)."""
        return self.state.member(b).copy()

    def _rows(self, a, shape: tuple[int, ...]) -> np.ndarray:
        """a as a float array of ``shape`` (B, ...) for the kernel (broadcast as the numpy path would)."""
        if type(a) is np.ndarray and a.shape == shape and a.dtype == np.float64:  # the loop's arrays: as they are
            return a
        a = np.asarray(a, float)
        return a if a.shape == shape else np.broadcast_to(a, shape)

    def activate(self, x: np.ndarray) -> StepRecord:
        """protocol §4 steps 2-3 from sensors x (B, 18): every activation, the phase control and the velocity
        at the current state, into ``record`` (the state is not changed). numpy always (the reference: ``step``
        runs the compiled kernel where it covers the controller)."""
        rec, mod = self.record, self.modulation
        self._x[...] = x
        self._y[...] = self.y  # y_sens and y_mot: one block of the record
        rec.p[...] = self.p
        np.take(self.y, RBF_CPG, axis=1, out=self._diff)
        self._diff -= self.m  # y - m of every RBF neuron
        sq_norm(self._diff, out=self._a)
        self._a *= self.neg_eps  # -eps |y - m|^2
        np.exp(self._a, out=self._a)
        drive = rec.a_sens
        if self._theta is not None:  # h(a - theta) / (1 - theta) of each activation (0 gives a itself)
            drive = np.maximum(drive - self._theta, 0.0) / (1.0 - self._theta)
        np.einsum("bij,bij->bj", self.w, drive, out=self._c)  # eq. (2)
        phase_control(rec.a_e, rec.a_f, self._x[:, :6], mod, out=rec.a)
        velocity(rec.a, self.p, mod, out=rec.nu)
        return rec

    def advance(self, d_e: np.ndarray, d_f: np.ndarray, eta: np.ndarray) -> None:
        """protocol §4 step 4: one explicit Euler step dt of every state with the values of :meth:`activate`.

        d_e, d_f: (B, 12) targets; eta: (B,) learning rates (0 freezes a member's weights). numpy always, as
        :meth:`activate`.
        """
        eta = np.asarray(eta, float)
        if eta.any():  # a member with eta = 0 adds exactly 0 to its weights
            self._d[:, :12], self._d[:, 12:] = d_e, d_f
            grossberg_update(self.m, self._diff, np.take(self._d, RBF_TARGET, axis=1, out=self._d_rbf), self.dt * eta)
        # all 30 CPGs (18 sensory driven by x, 12 motor driven by c) advance as one array
        dy = derivative(self.y, self._inputs, self.coef, out=self._dy, scratch=self._yh)
        if self.adaptation is None:
            dy *= self.dt[:, None, None]
        else:  # eq. (A1): dy/dt = omega f(y, c); omega then moves by (A2)-(A4) (cpgctl.neuro.adaptation)
            dy *= (self.dt * self.adaptation.omega)[:, None, None]
            self.adaptation.update(self.y, self._inputs, np.concatenate([d_e, d_f], axis=1), eta)
        self.y += dy
        self.p += self.modulation.gain * self.record.nu

    def step(self, x: np.ndarray, d_e: np.ndarray, d_f: np.ndarray, eta) -> StepRecord:
        """protocol §4 steps 2-4 from sensors x (B, 18) and targets d^e, d^f (B, 12); eta (B,) or a float.

        Returns the values of this step (before the update), views valid until the next step. Compiled
        (``cpgctl.neuro.kernel``, bit for bit :meth:`activate` then :meth:`advance`) where the kernel covers the controller.
        """
        if self._kernel is not None:
            k = self._kernel
            k.rbf_exponent(self._rows(x, self._shape_x), self.y, self.m, self.p, self.rec, self._neg_eps, self._diff)
            np.exp(self._a, out=self._a)  # numpy's exp, as activate's (see cpgctl.neuro.kernel)
            k.phase_euler(self.rec, self.p, *self._k_phase, self.y, self.m, self._diff, self._rows(d_e, self._shape_d),
                          self._rows(d_f, self._shape_d), self._rows(eta, self._shape_eta), *self._k_euler)
            return self.record
        rec = self.activate(x)
        self.advance(d_e, d_f, np.broadcast_to(np.asarray(eta, float), (self.batch,)))
        return rec

    def stepper(self, x: np.ndarray, d_e: np.ndarray, d_f: np.ndarray, eta: np.ndarray):
        """A call without arguments that makes :meth:`step` from these arrays as they are at each call (the
        loop's sensors, targets and rates, which their owners update in place); the inputs are checked once
        instead of at every step. Inputs the kernel could not read in place (another dtype or shape) make it
        call :meth:`step` itself."""
        k = self._kernel
        rows = [self._rows(a, shape) for a, shape in
                ((x, self._shape_x), (d_e, self._shape_d), (d_f, self._shape_d), (eta, self._shape_eta))] if k else []
        if k is None or any(r is not a for r, a in zip(rows, (x, d_e, d_f, eta))):
            return lambda: self.step(x, d_e, d_f, eta)
        first = (x, self.y, self.m, self.p, self.rec, self._neg_eps, self._diff)
        second = (self.rec, self.p, *self._k_phase, self.y, self.m, self._diff, d_e, d_f, eta, *self._k_euler)
        rbf_exponent, exp, a, phase_euler = k.rbf_exponent, np.exp, self._a, k.phase_euler

        def step() -> None:  # as step()'s compiled branch
            rbf_exponent(*first)
            exp(a, out=a)
            phase_euler(*second)

        return step

    def is_finite(self) -> np.ndarray:
        """(B,) every state of member b is finite."""
        return np.isfinite(self.y).all(axis=(1, 2)) & np.isfinite(self.m).all(axis=(1, 2)) & np.isfinite(self.p).all(axis=1)
