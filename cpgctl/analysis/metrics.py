"""Pure metric functions shared by summaries, reports, plots and tests (arrays in, numbers out).

Time runs along the first axis of every array; ``time`` is in seconds. A window "over the last
``last`` s" is the whole record when the record is shorter; a rate or a mean over fewer samples
than it needs is NaN, never an exception, so that a summary of a cut-short log still prints.
"""

from __future__ import annotations

import numpy as np

FINAL_WINDOW = 20.0
"""Seconds at the end of a scenario over which its final pose error is averaged (protocol §7)."""


# --------------------------------------------------------------------------- overlap (Fig. 6)
def target_windows(d: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [start, end) of the complete runs where a 1-D target d is 1.

    A window cut by the start or the end of the record is left out: its peak may lie outside it.
    """
    on = np.concatenate([[0], (np.asarray(d) > 0.5).astype(np.int8), [0]])
    edges = np.diff(on)
    n = len(d)
    return [(s, e) for s, e in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)) if s > 0 and e < n]


def overlap(a: np.ndarray, d: np.ndarray, time: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Target-activation overlap (protocol §6): for every neuron and every window where its target is 1,
    the peak activation inside that window.

    a, d: (T, n) activations and their targets (neuron n trained by target column n).
    Returns (t, neuron, peak), each (W,): window start time (s), neuron index, peak activation.
    """
    a, d = np.asarray(a), np.asarray(d)
    a2 = a.reshape(len(a), int(np.prod(a.shape[1:])))
    d2 = d.reshape(len(d), int(np.prod(d.shape[1:])))
    ts, ns, ps = [], [], []
    for n in range(a2.shape[1]):
        for s, e in target_windows(d2[:, n]):
            ts.append(time[s])
            ns.append(n)
            ps.append(a2[s:e, n].max())
    return np.array(ts, float), np.array(ns, int), np.array(ps, float)


def overlap_range(a: np.ndarray, d: np.ndarray, time: np.ndarray, last: float = 50.0) -> tuple[float, float]:
    """(min, max) of the overlap peaks of the windows that start in the last ``last`` seconds;
    NaN if there is no such window, or if a peak is NaN (a diverged log)."""
    t, _, peak = overlap(a, d, time)
    sel = t >= time[-1] - last if len(time) else np.zeros(0, bool)
    if not sel.any():
        return float("nan"), float("nan")
    return float(peak[sel].min()), float(peak[sel].max())


# --------------------------------------------------------------------------- walking
def tail(time: np.ndarray, last: float) -> np.ndarray:
    """Boolean mask of the samples in the last ``last`` seconds (all of them in a shorter record)."""
    time = np.asarray(time)
    return time >= time[-1] - last if len(time) else np.zeros(0, bool)


def _rate(step: float, t: np.ndarray) -> float:
    """``step`` per second over the times t (s); NaN for fewer than two samples."""
    return float(step / (t[-1] - t[0])) if len(t) > 1 else float("nan")


def net_speed(base_pos: np.ndarray, time: np.ndarray, last: float = 50.0) -> float:
    """Net horizontal displacement over the last ``last`` seconds divided by that time (m/s)."""
    sel = tail(time, last)
    xy = base_pos[sel, :2]
    return _rate(np.linalg.norm(xy[-1] - xy[0]), time[sel]) if len(xy) else float("nan")


def forward_speed(base_pos: np.ndarray, yaw: np.ndarray, time: np.ndarray, last: float = 50.0) -> float:
    """Displacement along the robot's own heading (the circular mean of the torso yaw, degrees, over
    the last ``last`` s) per second (m/s); negative when it walks backward."""
    sel = tail(time, last)
    if not sel.any():
        return float("nan")
    heading = np.radians(circ_mean_deg(yaw[sel]))
    step = base_pos[sel, :2][-1] - base_pos[sel, :2][0]
    return _rate(step[0] * np.cos(heading) + step[1] * np.sin(heading), time[sel])


def yaw_deg(quat: np.ndarray) -> np.ndarray:
    """Heading of the torso x-axis in the world xy-plane (degrees, (-180, 180]) from quaternions (..., 4)
    in MuJoCo's (w, x, y, z) order."""
    w, x, y, z = np.moveaxis(np.asarray(quat, float), -1, 0)
    return np.degrees(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def turn(yaw: np.ndarray, time: np.ndarray, last: float = 50.0) -> float:
    """Change of the torso heading (degrees, unwrapped) over the last ``last`` s; NaN for an empty record."""
    y = np.degrees(np.unwrap(np.radians(yaw[tail(time, last)])))
    return float(y[-1] - y[0]) if len(y) else float("nan")


def straightness(base_pos: np.ndarray, time: np.ndarray, period: float, last: float = 50.0) -> float:
    """Net displacement / path length over the last ``last`` s, the path sampled once a gait
    cycle (``period`` s) so that the body's sway inside a stride does not count as path."""
    sel = tail(time, last)
    t, xy = time[sel], base_pos[sel, :2]
    if len(t) < 2:
        return float("nan")
    idx = np.searchsorted(t, np.arange(t[0], t[-1] + 1e-9, period))
    idx = np.unique(np.append(idx[idx < len(t)], len(t) - 1))
    pts = xy[idx]
    path = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
    return float(np.linalg.norm(pts[-1] - pts[0]) / path) if path > 0 else float("nan")


# --------------------------------------------------------------------------- foot contacts
def touchdowns(contact: np.ndarray, time: np.ndarray, min_swing: float = 0.1) -> list[np.ndarray]:
    """Touch-down times of each leg (contact is (T, legs)): contact 0 -> 1 after the foot has
    been off the ground for at least ``min_swing`` s, so that a foot chattering on the floor
    during stance does not count as stepping."""
    c = np.asarray(contact) > 0.5
    dt = float(time[1] - time[0]) if len(time) > 1 else 1.0
    need = max(1, int(round(min_swing / dt)))
    out = []
    for k in range(c.shape[1]):
        off = (~c[:, k]).astype(np.int64)
        run = np.zeros(len(off), np.int64)  # length of the current off-ground run ending at each sample
        idx = np.flatnonzero(off)
        if len(idx):
            starts = np.r_[True, np.diff(idx) > 1]
            first = np.maximum.accumulate(np.where(starts, idx, 0))
            run[idx] = idx - first + 1
        down = np.flatnonzero(c[1:, k] & (run[:-1] >= need)) + 1
        out.append(time[down])
    return out


def _resultant(angles: np.ndarray) -> complex:
    """Mean of the unit vectors of ``angles`` (degrees): its angle is the circular mean, its length R."""
    return complex(np.exp(1j * np.radians(np.asarray(angles, float))).mean())


def circ_mean_deg(angles: np.ndarray) -> float:
    """Circular mean (degrees in [0, 360))."""
    return float(np.degrees(np.angle(_resultant(angles))) % 360.0)


def resultant_length(angles: np.ndarray) -> float:
    """Mean resultant length R of ``angles`` (degrees): 1 when they all coincide, 0 when they cancel
    (two angles 180 deg apart; evenly spread ones); NaN for none."""
    return abs(_resultant(angles)) if len(angles) else float("nan")


def circ_diff_deg(a: float, b: float) -> float:
    """Smallest absolute angular difference (degrees, 0..180)."""
    return float(abs((a - b + 180.0) % 360.0 - 180.0))


def touchdown_phases(contact: np.ndarray, time: np.ndarray, ref_leg: int = 0, last: float = 50.0) -> list[np.ndarray]:
    """Phase of each touch-down of every leg within the reference leg's strides (degrees in [0, 360), one
    array a leg).

    Each touch-down of leg k at t in the last ``last`` s within a complete reference stride
    [t_n, t_{n+1}) of the reference leg gives 360 (t - t_n) / (t_{n+1} - t_n). Touch-downs are found in
    the whole record, so that one early in the window whose swing began before it counts. The
    reference leg's own phases are all 0 (its R is 1 by construction: steps_per_cycle judges it).
    """
    n_legs = np.shape(contact)[1]
    sel = tail(time, last)
    if not sel.any():
        return [np.zeros(0) for _ in range(n_legs)]
    start = time[sel][0]
    downs = [tk[tk >= start] for tk in touchdowns(contact, time)]
    ref = downs[ref_leg]
    if len(ref) < 2:
        return [np.zeros(0) for _ in range(n_legs)]
    out = []
    for tk in downs:
        n = np.searchsorted(ref, tk, side="right") - 1
        ok = (n >= 0) & (n < len(ref) - 1)
        n = n[ok]
        out.append(360.0 * (tk[ok] - ref[n]) / (ref[n + 1] - ref[n]))
    return out


def contact_phases(contact: np.ndarray, time: np.ndarray, ref_leg: int = 0, last: float = 50.0) -> np.ndarray:
    """Touch-down phase of every leg relative to the reference leg's stride (degrees, (legs,)): the
    circular mean of its :func:`touchdown_phases`; NaN for a leg with no touch-down there."""
    return np.array([circ_mean_deg(ph) if len(ph) else np.nan
                     for ph in touchdown_phases(contact, time, ref_leg, last)])


def phase_concentration(contact: np.ndarray, time: np.ndarray, ref_leg: int = 0, last: float = 50.0) -> np.ndarray:
    """Phase concentration R of every leg's touch-downs (the mean resultant length of its
    :func:`touchdown_phases`, (legs,)): 1 for a leg that touches down at one phase of the stride, lower
    for one that double-steps or drifts; NaN for a leg with no touch-down there."""
    return np.array([resultant_length(ph) for ph in touchdown_phases(contact, time, ref_leg, last)])


def steps_per_cycle(contact: np.ndarray, time: np.ndarray, period: float, last: float = 50.0) -> np.ndarray:
    """Touch-downs (:func:`touchdowns`, after a real swing) of every leg per gait cycle, (legs,).

    Counted over the last whole number K of gait cycles (``period`` s) in the last ``last`` s: the
    last round(K period / dt) samples, so that a leg stepping once a period counts exactly K,
    wherever its touch-downs fall. 0 for a leg that never lifts; NaN if the window holds no cycle.
    """
    n_legs = np.shape(contact)[1]
    sel = tail(time, last)
    if not sel.any():
        return np.full(n_legs, np.nan)
    dt = float(time[1] - time[0]) if len(time) > 1 else float(period)
    cycles = int(np.floor(sel.sum() * dt / period + 1e-9))
    if cycles < 1:
        return np.full(n_legs, np.nan)
    first = time[len(time) - int(round(cycles * period / dt))]
    return np.array([np.sum(tk >= first - 0.5 * dt) / cycles for tk in touchdowns(contact, time)], float)


STEPS_PER_CYCLE = (0.9, 1.1)
"""Touch-downs per cycle of a leg that steps once per cycle (issue 15)."""
MIN_CONCENTRATION = 0.9
"""Least phase concentration R of the touch-downs of a leg that steps at one phase (issue 15)."""


def clean_legs(steps: np.ndarray, concentration: np.ndarray) -> np.ndarray:
    """Legs that step cleanly, (legs,) booleans: once per cycle (STEPS_PER_CYCLE) at one phase
    (R >= MIN_CONCENTRATION); a NaN fails. A leg that double-steps or drags fails, whatever its mean phase."""
    s, r = np.asarray(steps, float), np.asarray(concentration, float)
    lo, hi = STEPS_PER_CYCLE
    return (s >= lo) & (s <= hi) & (r >= MIN_CONCENTRATION)


def group_spread(phases: np.ndarray, group: list[int]) -> float:
    """Largest pairwise circular difference (degrees) of the phases of the legs in ``group`` (0-based)."""
    g = [phases[k] for k in group]
    return max((circ_diff_deg(a, b) for a in g for b in g), default=0.0)


def target_phases(swing_start: dict[int, float], ref_leg: int = 1) -> np.ndarray:
    """Touch-down phase of legs 1..6 relative to ``ref_leg`` that a gait prescribes (degrees, (6,))."""
    return np.array([((swing_start[k] - swing_start[ref_leg]) % 1.0) * 360.0 for k in range(1, 7)])


def gait_phase_error(phases: np.ndarray, target: np.ndarray, legs: np.ndarray | None = None) -> float:
    """Mean circular difference (degrees) between measured and prescribed leg phases, over the legs
    where ``legs`` (booleans) is true (all legs without it); NaN over no leg. The summary passes
    :func:`clean_legs`: the mean phase of a leg that does not step once per cycle means nothing."""
    keep = np.ones(len(phases), bool) if legs is None else np.asarray(legs, bool)
    diffs = [circ_diff_deg(a, b) for a, b, k in zip(phases, target, keep) if k]
    return float(np.mean(diffs)) if diffs else float("nan")


def duty_factor(contact: np.ndarray, time: np.ndarray, last: float = 50.0) -> np.ndarray:
    """Fraction of time each foot is on the ground in the last ``last`` s, (legs,); NaN for an empty record."""
    c = np.asarray(contact, float)[tail(time, last)]
    return c.mean(axis=0) if len(c) else np.full(c.shape[1], np.nan)


# --------------------------------------------------------------------------- synchronisation (protocol §7)
def shift_steps(delta: float, dt: float) -> int:
    """Delta in network steps."""
    return int(round(delta / dt))


def shifted_reference(p_ref: np.ndarray, time: np.ndarray, t_shift: float, delta: float, dt: float) -> np.ndarray:
    """p^ref(t - Delta [t >= t_shift]) for every row t of p_ref (T, joints); before t = Delta the
    reference is held at its first value."""
    n = shift_steps(delta, dt)
    idx = np.arange(len(time))
    idx = np.where(time >= t_shift - 1e-9, np.maximum(idx - n, 0), idx)
    return p_ref[idx]


def pose_error(p: np.ndarray, p_target: np.ndarray, joints: list[int]) -> np.ndarray:
    """e(t) = RMS over ``joints`` of p_j(t) - p^target_j(t) (degrees), (T,)."""
    diff = p[:, joints] - p_target[:, joints]
    return np.sqrt(np.mean(diff**2, axis=1))


def recovery_time(error: np.ndarray, time: np.ndarray, t_shift: float, threshold: float) -> float:
    """Seconds after t_shift from which the error stays below ``threshold`` to the end; NaN if never,
    or if the record ends before t_shift. A NaN error (a diverged run) counts as not below."""
    after = time >= t_shift
    if not after.any():
        return float("nan")
    above = after & ~(np.asarray(error) < threshold)
    if not above.any():
        return 0.0
    last_above = np.flatnonzero(above)[-1]
    if last_above == len(time) - 1:
        return float("nan")
    return float(time[last_above + 1] - t_shift)


def cycle_recovery_time(error: np.ndarray, time: np.ndarray, t_shift: float, threshold: float,
                        period: float) -> float:
    """Recovery judged on the cycle (issue 12): seconds after t_shift from which the error's RMS over
    one gait period stays below ``threshold`` to the end; NaN if it never does.

    r(t) = sqrt(mean of e^2 over the P = round(period / dt) samples ending at t) (a trailing window:
    what an observer knows at t; just after t_shift it includes samples before it, where e ~ 0 by
    construction; near the start of the record it is over the samples there are). Recovery
    is at the first t >= t_shift with r(t') < threshold for every t' >= t, and the record must go on
    for at least one full period after it (P samples from t on): a trace that dips below only in its
    last samples has not recovered. With the error already below on every cycle, 0.
    """
    e2 = np.asarray(error, dtype=np.float64) ** 2
    time = np.asarray(time, dtype=np.float64)
    n = len(e2)
    if n == 0:
        return float("nan")
    dt = float(time[1] - time[0]) if n > 1 else 1.0
    p = max(1, int(round(period / dt)))
    cs = np.concatenate([[0.0], np.cumsum(e2)])
    end = np.arange(1, n + 1)  # window of sample i: [max(0, i + 1 - p), i + 1)
    start = np.maximum(end - p, 0)
    rms = np.sqrt(np.maximum(cs[end] - cs[start], 0.0) / (end - start))
    first = int(np.searchsorted(time, t_shift - 1e-9, side="left"))
    above = np.flatnonzero(rms[first:] >= threshold)
    if first < n and not len(above) and n - first >= p:
        return 0.0
    rec = first if not len(above) else first + int(above[-1]) + 1
    if rec >= n or n - rec < p:
        return float("nan")
    return max(0.0, float(time[rec] - t_shift))


def mean_last(values: np.ndarray, time: np.ndarray, last: float = 20.0) -> float:
    """Mean over the last ``last`` seconds; NaN for an empty record."""
    v = np.asarray(values)[tail(time, last)]
    return float(np.mean(v)) if len(v) else float("nan")


# --------------------------------------------------------------------------- binding (Fig. 4, Sec. VI)
def cycle_of(y: np.ndarray, period_steps: int) -> np.ndarray:
    """The last ``period_steps`` states of a CPG trajectory y (T, 4): one sampled limit cycle."""
    return np.asarray(y)[-period_steps:]


def binding_phases(weights: np.ndarray, cycle: np.ndarray) -> np.ndarray:
    """Cycle fraction of the limit-cycle point nearest to each weight: weights (n, 4), cycle (P, 4) -> (n,)."""
    d = np.linalg.norm(weights[:, None, :] - cycle[None, :, :], axis=-1)
    return np.argmin(d, axis=1) / len(cycle)


def count_segments(phases: np.ndarray, tolerance: float = 1 / 18) -> int:
    """Number of groups of cycle fractions (single linkage on the circle, gaps > ``tolerance`` split)."""
    ph = np.sort(np.mod(phases, 1.0))
    if len(ph) < 2:
        return len(ph)
    gaps = np.diff(np.r_[ph, ph[0] + 1.0])
    return max(1, int((gaps > tolerance).sum()))


def cosine_similarity(weights: np.ndarray) -> np.ndarray:
    """Cosine similarity between weight vectors: (n, D) -> (n, n)."""
    w = np.asarray(weights, float)
    unit = w / np.linalg.norm(w, axis=1, keepdims=True)
    return unit @ unit.T


def group_similarity(sim: np.ndarray, groups: list[list[int]]) -> tuple[float, float]:
    """Mean similarity within groups and between groups (0-based indices into sim)."""
    label = {i: g for g, members in enumerate(groups) for i in members}
    idx = sorted(label)
    within = [sim[a, b] for a in idx for b in idx if a < b and label[a] == label[b]]
    between = [sim[a, b] for a in idx for b in idx if a < b and label[a] != label[b]]
    return float(np.mean(within)), float(np.mean(between))
