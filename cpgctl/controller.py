"""The four-layer trainable phase controller (Sec. IV-A, Fig. 1a; eq. 1-3, 4-6; SPEC 4).

Layers: sensory CPG (18) -> sensory RBF (18 x 12) -> motor CPG (12) -> motor RBF (12 e + 12 f),
then the phase control modulation into commanded joint angles p (degrees). The architecture
is only the routing matrix W (see ``routing``); there is no per-architecture branch here.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from cpgctl.config import NetworkConfig, RunConfig
from cpgctl.grossberg import grossberg_step
from cpgctl.matsuoka import euler_step
from cpgctl.modulation import Modulation, advance, phase_control, velocity
from cpgctl.rbf import phi
from cpgctl.routing import routing_matrix


@dataclass
class ControllerState:
    """Everything that evolves: CPG states, RBF weights and the commanded angles."""

    y_sens: np.ndarray  # (18, 4) sensory CPGs (u1, u2, v1, v2)
    m_sens: np.ndarray  # (18, 12, 4) sensory RBF weights m^sens_{i,j}
    y_mot: np.ndarray  # (12, 4) motor CPGs
    m_mot: np.ndarray  # (12, 2, 4) motor RBF weights: [:, 0] extensor m^e, [:, 1] flexor m^f
    p: np.ndarray  # (12,) commanded angles, degrees

    @property
    def m_e(self) -> np.ndarray:
        """(12, 4) extensor RBF weights m^e_j."""
        return self.m_mot[:, 0]

    @property
    def m_f(self) -> np.ndarray:
        """(12, 4) flexor RBF weights m^f_j."""
        return self.m_mot[:, 1]

    def copy(self) -> "ControllerState":
        return ControllerState(**{f.name: getattr(self, f.name).copy() for f in fields(self)})


@dataclass
class StepRecord:
    """Values of one step t, all computed from the states at the start of step t (SPEC 4)."""

    x: np.ndarray  # (18,) sensors
    y_sens: np.ndarray  # (18, 4)
    a_sens: np.ndarray  # (18, 12) sensory RBF activations
    c: np.ndarray  # (12,) motor CPG input, eq. (2)
    y_mot: np.ndarray  # (12, 4)
    a_e: np.ndarray  # (12,)
    a_f: np.ndarray  # (12,)
    a: np.ndarray  # (12,) combined phase control, eq. (4)-(5)
    nu: np.ndarray  # (12,) velocity, eq. (6)
    p: np.ndarray  # (12,) commanded angle p[t], degrees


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
    layers = [(net.sensory_coupling, 18), (net.motor_coupling, 12)]
    if all(c.lambda1 is None and c.lambda2 is None for c, _ in layers):
        return None
    lam1 = np.concatenate([np.full(n, shared.lambda1 if c.lambda1 is None else c.lambda1) for c, n in layers])
    lam2 = np.concatenate([np.full(n, shared.lambda2 if c.lambda2 is None else c.lambda2) for c, n in layers])
    return lam1, lam2


class PhaseController:
    """Holds the state and applies one network step of SPEC 4 (steps 2-4)."""

    def __init__(self, net: NetworkConfig, w: np.ndarray, modulation: Modulation, state: ControllerState):
        self.net = net
        self.w = w
        self.modulation = modulation
        self.state = state
        self.coupling = layer_coupling(net)

    @classmethod
    def from_run(cls, run: RunConfig, seed: int | None = None) -> "PhaseController":
        seed = run.training.seed if seed is None else seed
        modulation = Modulation.from_robot(run.robot)
        state = initial_state(run.network, modulation, np.random.default_rng(seed))
        return cls(run.network, routing_matrix(run.architecture), modulation, state)

    def activations(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """a^sens (18, 12), c (12,) of eq. (2) routed by W, a^e (12,), a^f (12,) at the current state."""
        s = self.state
        a_sens = phi(s.y_sens[:, None, :], s.m_sens, self.net.eps_sensory)
        theta = self.net.activation_threshold
        drive = a_sens if not theta else np.maximum(a_sens - theta, 0.0) / (1.0 - theta)
        c = np.einsum("ij,ij->j", self.w, drive)
        # the 24 motor RBF neurons (extensor, flexor of each joint) as one (12, 2) population
        a_mot = phi(s.y_mot[:, None, :], s.m_mot, self.net.eps_motor)
        return a_sens, c, a_mot[:, 0], a_mot[:, 1]

    def step(self, x: np.ndarray, d_e: np.ndarray, d_f: np.ndarray, eta: float) -> StepRecord:
        """Advance by one Euler step dt from sensors x (18,) and targets d^e, d^f (12,).

        eta = 0 freezes the weights (evaluation). Returns the values of this step (before update).
        """
        s, net, dt = self.state, self.net, self.net.dt
        a_sens, c, a_e, a_f = self.activations(x)
        a = phase_control(a_e, a_f, x[:6], self.modulation)
        nu = velocity(a, s.p, self.modulation)
        record = StepRecord(x, s.y_sens, a_sens, c, s.y_mot, a_e, a_f, a, nu, s.p)
        # all 30 CPGs (18 sensory driven by x, 12 motor driven by c) advance as one array
        y = euler_step(np.concatenate((s.y_sens, s.y_mot)), np.concatenate((x, c)), net.matsuoka, dt, self.coupling)
        if eta:
            s.m_sens = grossberg_step(s.m_sens, s.y_sens[:, None, :], d_e[None, :], eta, dt)
            d_mot = np.empty((12, 2))
            d_mot[:, 0], d_mot[:, 1] = d_e, d_f
            s.m_mot = grossberg_step(s.m_mot, s.y_mot[:, None, :], d_mot, eta, dt)
        s.y_sens, s.y_mot = y[:18], y[18:]
        s.p = advance(s.p, nu, self.modulation)
        return record

    def is_finite(self) -> bool:
        s = self.state
        return all(np.isfinite(getattr(s, f.name)).all() for f in fields(s))
