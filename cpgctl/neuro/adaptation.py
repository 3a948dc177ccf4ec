"""Frequency adaptation of the CPGs (beyond the paper; the paper names it as future work, Sec. VI).

Every member of a controller has one frequency factor omega shared by its 30 CPGs, which then obey
eq. (7)-(10) time-scaled:

    dy/dt = omega f(y, c)                                                        (A1)

(a pure time scaling: the limit cycle keeps its shape in (u, v), so a learned RBF binding keeps its
meaning; the period is T0 / omega). omega starts at tuned_period / T (the paper's ratio of free to gait
period, 1 at its 2.23 s gait) and follows two terms, evaluated on the CPGs j of ``AdaptationConfig.layers``
(sensory by default) at their phase phi_j in [0, 1):

* Hebbian (Righetti, Buchli & Ijspeert, Physica D 216, 2006, generalised to any limit-cycle oscillator):
  the input of CPG j on u2, I_j = lambda2 / gamma h(input_j - lambda1) (eq. 10), times the phase
  response Z(phi) of the free cycle (cycles per unit u2) gives the phase the input pushes; omega
  integrates it (off by default: ``hebbian_gain`` 0):

    domega_H/dt = eps_H T0 omega mean_j I_j Z(phi_j)                           (A2)

* Frequency detector: the drive s_j(t) seen in CPG j's frame, its mean m_j removed, low-passed twice,

    tau_d dm_j/dt = s_j - m_j,  tau_d dz1_j/dt = (s_j - m_j) exp(-2 pi i phi_j) - z1_j,
    tau_d dz_j/dt = z1_j - z_j                                                  (A3)

  turns at the frequency error 2 pi (f_drive - f_CPG); its rate weighted by |z_j|^2 (numerator and
  denominator low-passed with tau_d), taken zero inside a dead band, corrects omega:

    Df = sum_j Im(conj(z_j) dz_j/dt) / (2 pi sum_j |z_j|^2),  domega_D/dt = K T0 DB(Df)   (A4)

  While the weights learn (eta > 0) s_j is the target pulse d^e_j of motor CPG j and K, DB are
  ``detector_gain``, ``dead_band`` (the gait's period anchors omega); when they are frozen (evaluation)
  s_j = I_j and K, DB are ``follow_gain``, ``follow_dead_band`` (omega follows what the CPGs receive).
  For the first ``warmup`` s after a start the filters run and omega stays.

omega += dt (domega_H + domega_D), then clipped to [omega_min, omega_max] (the steps at a bound are
counted: ``Adaptation.clipped``). The phase phi of a state and Z are tables of the free cycle
(input 0), computed at start-up (:func:`free_cycle`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from cpgctl.config import AdaptationConfig, MatsuokaConfig, NetworkConfig
from cpgctl.neuro.matsuoka import cpg_periods
from cpgctl.neuro.matsuoka import U1, U2, V1, V2, euler_step, rising_crossings, simulate

SETTLE = 40.0
"""Seconds the free oscillator runs before its cycle is tabulated."""
PRC_DELTA = 1e-3
"""Perturbation of u2 that measures the phase response."""
PRC_CYCLES = 6
"""Cycles after which the phase shift of a perturbed state is read."""

_LAYERS = {"motor": slice(18, 30), "sensory": slice(0, 18), "all": slice(0, 30)}


@dataclass(frozen=True)
class FreeCycle:
    """The free cycle (input 0) of eq. (7)-(10) at omega = 1: period T0 (s), the angle of (U, V)
    about its centre at each tabulated phase, and the phase response Z (cycles per unit u2)."""

    period: float
    center: tuple[float, float]
    angle: np.ndarray  # (N + 1,) unwrapped angle, increasing, of phases phase[k]
    phase: np.ndarray  # (N + 1,) cycle fractions, phase[0] = 0 at the upward crossing of U
    prc: np.ndarray  # (N,) Z at phases k / N

    def phase_of(self, y: np.ndarray) -> np.ndarray:
        """Phase in [0, 1) of states y (..., 4) (near the cycle) from their angle in the (U, V) plane."""
        a = np.arctan2(y[..., V2] - y[..., V1] - self.center[1], y[..., U2] - y[..., U1] - self.center[0])
        a = self.angle[0] + np.mod(a - self.angle[0], 2 * np.pi)
        return np.interp(a, self.angle, self.phase) % 1.0

    def response(self, phase: np.ndarray) -> np.ndarray:
        """Z at cycle fractions ``phase`` (linear interpolation, periodic)."""
        n = len(self.prc)
        x = np.asarray(phase) * n
        k = np.floor(x).astype(int) % n
        w = x - np.floor(x)
        return (1 - w) * self.prc[k] + w * self.prc[(k + 1) % n]


@lru_cache(maxsize=8)
def free_cycle(p: MatsuokaConfig, dt: float) -> FreeCycle:
    """Tabulate the free cycle of one CPG (Euler, dt) and its phase response to u2 (protocol: start-up)."""
    settle = int(round(SETTLE / dt))
    y = simulate(np.array([0.1, 0.0, 0.0, 0.0]), np.zeros(settle + int(round(10 / dt))), p, dt)[settle:]
    u, v = y[:, U2] - y[:, U1], y[:, V2] - y[:, V1]
    crossings = rising_crossings(u, dt)
    if len(crossings) < 3:
        raise ValueError("the CPG does not oscillate at its parameters (no free cycle to adapt)")
    t0 = float(np.mean(np.diff(crossings)))
    start = int(np.ceil(crossings[0] / dt))
    n = int(np.floor(t0 / dt))
    cyc = y[start:start + n + 1]
    center = (float(np.mean(u[start:start + n])), float(np.mean(v[start:start + n])))
    ph = ((start + np.arange(n + 1)) * dt - crossings[0]) / t0
    ang = np.unwrap(np.arctan2(cyc[:, V2] - cyc[:, V1] - center[1], cyc[:, U2] - cyc[:, U1] - center[0]))
    if np.any(np.diff(ang) <= 0):
        raise ValueError("the free cycle does not turn about its centre (no phase from the angle)")
    angle = np.concatenate([ang, [ang[0] + 2 * np.pi]])  # closed: one turn on is one cycle on
    phase = np.concatenate([ph, [ph[0] + 1.0]])
    table = FreeCycle(t0, center, angle, phase, np.zeros(1))
    # phase response: states at phases k / N, u2 perturbed, run PRC_CYCLES cycles beside the unperturbed
    m = 100
    base = np.array([cyc[int(round(k * n / m)) % n] for k in range(m)])
    pert = base.copy()
    pert[:, U2] += PRC_DELTA
    steps = int(round(PRC_CYCLES * t0 / dt))
    zero = np.zeros(m)
    for _ in range(steps):
        base = euler_step(base, zero, p, dt)
        pert = euler_step(pert, zero, p, dt)
    shift = (table.phase_of(pert) - table.phase_of(base) + 0.5) % 1.0 - 0.5
    return FreeCycle(t0, center, angle, phase, shift / PRC_DELTA)


class Adaptation:
    """omega (B,) of B members and the state of its rule (A2)-(A4); members without adaptation keep
    omega = 1 exactly and are never updated."""

    def __init__(self, nets: list[NetworkConfig], omega: np.ndarray | None = None, periods: list[float] | None = None):
        """``omega``: the start values (B,); None: each config's start for the gait ``periods`` (s)."""
        self.on = np.array([n.adaptation.enabled for n in nets])
        cfgs = [n.adaptation if n.adaptation.enabled else AdaptationConfig() for n in nets]
        self.cycles = [free_cycle(n.matsuoka, n.dt) for n in nets]
        self.t0 = np.array([c.period for c in self.cycles])
        if omega is None:
            omega = [c.start(p) if on else 1.0 for c, p, on in zip(cfgs, periods or [c.tuned_period for c in cfgs], self.on)]
        self.omega = np.array(omega, float)
        self.lo = np.array([c.omega_min for c in cfgs])
        self.hi = np.array([c.omega_max for c in cfgs])
        self.eps_h = np.array([c.hebbian_gain for c in cfgs])
        self.k_d = np.array([c.detector_gain for c in cfgs])
        self.k_f = np.array([c.follow_gain for c in cfgs])
        self.dead_f = np.array([c.follow_dead_band for c in cfgs])
        self.tau_d = np.array([c.detector_tau for c in cfgs])
        self.by_drive = np.array([c.detector_weights == "drive" for c in cfgs])
        self.dead = np.array([c.dead_band for c in cfgs])
        self.warmup = np.array([int(round(c.warmup / n.dt)) for c, n in zip(cfgs, nets)])
        self.layers = [_LAYERS[c.layers] for c in cfgs]
        self.gain = np.array([n.matsuoka.lambda2 / n.matsuoka.gamma for n in nets])
        self.lambda1 = np.array([n.matsuoka.lambda1 for n in nets])
        self.dt = np.array([n.dt for n in nets])
        b = len(nets)
        self.z, self.z1, self.mean = np.zeros((b, 30), complex), np.zeros((b, 30), complex), np.zeros((b, 30))
        self.df = np.zeros(b)
        self.cross, self.power, self.strength = np.zeros((b, 30)), np.zeros((b, 30)), np.zeros((b, 30))
        self.clipped = np.zeros(b, dtype=np.int64)
        self.history: list[np.ndarray] = []

    def update(self, y: np.ndarray, inputs: np.ndarray, d: np.ndarray, eta: np.ndarray) -> None:
        """One Euler step dt of (A2)-(A4) from the states y (B, 30, 4) and inputs (B, 30) at the start of
        the step, the targets d (B, 24) = [d^e, d^f] and the learning rates eta (B,)."""
        self.history.append(self.omega.copy())
        for b in np.flatnonzero(self.on):
            layer = self.layers[b]
            cyc = self.cycles[b]
            phi = cyc.phase_of(y[b, layer])
            drive = self.gain[b] * np.maximum(inputs[b, layer] - self.lambda1[b], 0.0)
            hebb = self.eps_h[b] * self.t0[b] * self.omega[b] * np.mean(drive * cyc.response(phi))
            if eta[b] > 0:  # the extensor target pulses (one a cycle) of the motor joints, CPG j <-> joint j
                sl, s, phi_s = slice(18, 30), d[b, :12], cyc.phase_of(y[b, 18:30])
            else:
                sl, s, phi_s = layer, drive, phi
            k = self.dt[b] / self.tau_d[b]
            mean, z1, z = self.mean[b, sl], self.z1[b, sl], self.z[b, sl]
            mean += k * (s - mean)
            z1 += k * ((s - mean) * np.exp(-2j * np.pi * phi_s) - z1)  # (A3), one phasor per CPG, the drive's
            z_old = z.copy()                                           # mean removed, low-passed twice
            z += k * (z1 - z)
            # (A4) the rate of arg z_j per CPG (numerator and |z_j|^2 low-passed), weighted by |z_j|^2 (a phasor
            # too small to have a direction weighs little; per CPG, so that pulses of joints half a cycle apart
            # do not cancel), or by the power of CPG j's drive (detector_weights: drive): |z_j|^2 is shrunk by
            # the low-pass the faster z_j turns ((1 + (2 pi Df tau_d)^2)^-2: 0.03 at 0.09 Hz, tau_d = 4 s), so
            # CPGs whose drive keeps their own rhythm (a still phasor) outweigh those that carry a large error
            cross, power, strength = self.cross[b, sl], self.power[b, sl], self.strength[b, sl]
            cross += k * (np.imag(np.conj(z_old) * z) / (2 * np.pi * self.dt[b]) - cross)
            power += k * (np.abs(z) ** 2 - power)
            strength += k * ((s - mean) ** 2 - strength)
            rate = np.divide(cross, power, out=np.zeros_like(cross), where=power > 0)
            weight = strength if self.by_drive[b] else power
            total = np.sum(weight)
            self.df[b] = np.sum(weight * rate) / total if total > 0 else 0.0
            if len(self.history) <= self.warmup[b]:
                continue
            learning = eta[b] > 0
            dead, gain = (self.dead[b], self.k_d[b]) if learning else (self.dead_f[b], self.k_f[b])
            err = np.sign(self.df[b]) * max(abs(self.df[b]) - dead, 0.0)
            omega = self.omega[b] + self.dt[b] * (hebb + gain * self.t0[b] * err)
            if not self.lo[b] <= omega <= self.hi[b]:
                self.clipped[b] += 1
                omega = min(max(omega, self.lo[b]), self.hi[b])
            self.omega[b] = omega

    def omega_of(self, b: int, steps: int) -> np.ndarray:
        """omega of member b at the start of each of its first ``steps`` steps."""
        return np.array([row[b] for row in self.history[:steps]])


# --------------------------------------------------------------------------- logs
OMEGA = "adaptation/omega"
"""The log's dataset of omega at the start of each step (cpgctl.store.schema.ADAPTATION_SERIES)."""
ATTR = "adaptation"
"""The log's JSON attribute: final omega, its period, the measured motor CPG period, the clipped steps."""


def omega_summary(omega: np.ndarray, net: NetworkConfig, motor_y: np.ndarray | None, last: float = 50.0) -> dict:
    """What a log says of its omega series: the final value, the period T0 / omega it gives, the mean
    period of the motor CPGs over the last ``last`` s (from ``motor_y`` (T, 12, 4), if logged) and the
    steps omega spent clipped at a bound (with a warning text when there were any)."""
    cfg, t0 = net.adaptation, free_cycle(net.matsuoka, net.dt).period
    clipped = int(np.count_nonzero((omega <= cfg.omega_min) | (omega >= cfg.omega_max)))
    measured = float("nan")
    if motor_y is not None and len(motor_y) > 2:
        tail = np.asarray(motor_y[-int(round(last / net.dt)):], float)
        periods = cpg_periods(tail, net.dt)
        measured = float(np.nanmean(periods)) if np.isfinite(periods).any() else float("nan")
    out = {"omega_final": float(omega[-1]) if len(omega) else float("nan"), "t0": t0,
           "period_omega": t0 / float(omega[-1]) if len(omega) else float("nan"),
           "period_measured": measured, "clipped_steps": clipped}
    if clipped:
        out["warning"] = (f"omega was clipped to [{cfg.omega_min:g}, {cfg.omega_max:g}] for {clipped} of "
                          f"{len(omega)} steps: the adaptation gains run it away")
    return out


def write_omega(writer, omega: np.ndarray, net: NetworkConfig) -> dict:
    """Write the omega series into an open log and return the log attribute (``ATTR``) describing it."""
    y = writer.file["motor_cpg/y"][:] if "motor_cpg/y" in writer.file else None
    summary = omega_summary(omega, net, y)
    writer.write(OMEGA, np.asarray(omega, np.float64), units="1 (dy/dt = omega f)",
                 omega_min=net.adaptation.omega_min, omega_max=net.adaptation.omega_max,
                 clipped_steps=summary["clipped_steps"])
    return {ATTR: json.dumps(summary)}


def trained_omega(attrs: dict) -> float | None:
    """The final omega of a training log (None for a run without adaptation)."""
    text = attrs.get(ATTR)
    return None if text is None else float(json.loads(text)["omega_final"])


def summary_line(attrs: dict) -> str | None:
    """One line for the user from a log's ``ATTR`` (None without adaptation)."""
    text = attrs.get(ATTR)
    if text is None:
        return None
    s = json.loads(text)
    line = (f"frequency adaptation: omega {s['omega_final']:.4f} (period T0 / omega {s['period_omega']:.4f} s, "
            f"motor CPGs {s['period_measured']:.4f} s)")
    return line + ("; warning: " + s["warning"] if "warning" in s else "")


# --------------------------------------------------------------------------- the period-change scenario
def source_time(time: np.ndarray, t_shift: float, factor: float) -> np.ndarray:
    """The reference time the period-change scenario replays at each time t: t before t_shift, then
    t_shift + (t - t_shift) / factor (the reference's rhythm stretched to ``factor`` times its period)."""
    time = np.asarray(time, float)
    return np.where(time >= t_shift - 1e-9, t_shift + (time - t_shift) / factor, time)


def reference_steps(n_steps: int, dt: float, t_shift: float, factor: float) -> int:
    """Steps of reference a period-change run of n_steps replays (more than n_steps when it speeds up)."""
    return max(n_steps, int(np.ceil(source_time(np.array([(n_steps - 1) * dt]), t_shift, factor)[0] / dt)) + 2)


def scaled_reference(p_ref: np.ndarray, time: np.ndarray, t_shift: float, factor: float, dt: float) -> np.ndarray:
    """p^ref (T_ref, 12) time-scaled from t_shift: row t = p^ref(source_time(t)), linear between samples
    (exact at t < t_shift, where it is the reference itself)."""
    src = source_time(time, t_shift, factor) / dt
    k = np.minimum(np.floor(src + 1e-9).astype(int), len(p_ref) - 2)
    w = np.clip(src - k, 0.0, 1.0)[:, None]
    w[w < 1e-9] = 0.0
    return (1 - w) * p_ref[k] + w * p_ref[k + 1]
