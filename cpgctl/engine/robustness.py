"""The measures of a robustness scenario (beyond the paper): what a user looks at when the world is less kind.

All of them compare the scenario run with the undisturbed reference run of the same controller from the
same start (``DIR/reference.h5``), over the same window: the last ``WINDOW`` seconds of the run (all of
it after the onset, when that is shorter). Walking measures are those of the training summary
(``metrics``: net and forward speed, straightness, heading, torso height, foot-contact phases):

* ``net_speed`` (m/s, any direction), ``progress_speed`` (m/s, along the reference's direction of travel over
  the window: negative when it slides back) and ``speed_retained`` = progress_speed / the reference's net speed;
* ``straightness`` (net displacement / path, once a cycle) and ``heading_drift`` (degrees): the change of
  the torso heading from the onset to the end, less the reference's over the same interval;
* ``torso_height`` (m, mean over the window), ``min_torso_height`` (after the onset and the first START s), ``collapsed``
  (torso_height below ``COLLAPSED`` of the reference's: it walks on its belly) and ``fell``: the run
  diverged (the torso tilted past robot.flip_tilt, or the state went non-finite), at ``fall_time``;
  every other measure of a fallen run is NaN;
* ``gait_phase_error`` (degrees): mean circular difference between the legs' touch-down phases (relative
  to leg 1) and the gait's, over the legs that step cleanly (``metrics.clean_legs``), as the training
  summary; ``gait_phase_error_all_legs`` over every leg; ``steps_cleanly``;
* ``coherence``: the motor CPGs' phase coherence C(t) = |mean_{j>1} exp(i(psi_j(t) - psi_j^ref))| in
  [0, 1], where psi_j = phi_j - phi_1 is CPG j's phase relative to coxa(1)'s (phi from the analytic
  signal of u1 - u2, eq. 7-10) and psi_j^ref its circular mean over the reference's window (the trained
  pattern); 1 = every CPG keeps its trained relative phase. Summary: its mean over the window
  (``coherence``, with ``reference_coherence``) and the least one-cycle mean after the onset
  (``coherence_min``). The series is the log's ``evaluation/coherence``.
"""

from __future__ import annotations

import json

import numpy as np

from cpgctl.analysis import metrics
from cpgctl.engine.disturbance import RobustnessDisturbance, cut_sensor_indices, leg_joints, shift_start
from cpgctl.robot.world import TERRAIN_DATASET, World, changes_model

WINDOW = 30.0
"""Seconds at the end of a run over which the measures are taken."""
START = 5.0
"""Seconds the robot takes to pick the walk up from standing (its torso dips): left out of ``min_torso_height``."""
COLLAPSED = 0.5
"""A torso lower than this fraction of the reference's (mean over the window) has collapsed."""
NAMES = ("net_speed", "reference_net_speed", "progress_speed", "speed_retained", "forward_speed", "straightness", "heading_drift",
         "torso_height", "reference_torso_height", "min_torso_height", "collapsed", "fell", "fall_time",
         "gait_phase_error", "gait_phase_error_all_legs", "steps_cleanly", "coherence", "coherence_min",
         "reference_coherence", "onset")
COLUMNS = [f"robustness_{name}" for name in NAMES]
"""Their columns in ``cpgctl evaluate compare``'s table and the sweep table."""
SERIES = ("time", "robot/base_pos", "robot/quat", "robot/contact", "motor_cpg/y")
"""What the measures read from a scenario log and its reference."""


def _analytic_phase(s: np.ndarray) -> np.ndarray:
    """Phase (rad) of the analytic signal of the columns of s (T, n), mean removed (the Hilbert transform by FFT)."""
    s = s - s.mean(axis=0)
    n = len(s)
    spec = np.fft.fft(s, axis=0)
    h = np.zeros(n)
    h[0] = 1.0
    if n % 2 == 0:
        h[n // 2] = 1.0
        h[1:n // 2] = 2.0
    else:
        h[1:(n + 1) // 2] = 2.0
    return np.angle(np.fft.ifft(spec * h[:, None], axis=0))


def relative_phases(y_mot: np.ndarray) -> np.ndarray:
    """psi_j(t) = phi_j - phi_1 (T, 11), rad: each motor CPG's phase relative to coxa(1)'s (y_mot (T, 12, 4))."""
    y = np.asarray(y_mot, float)
    phi = _analytic_phase(y[:, :, 0] - y[:, :, 1])
    return phi[:, 1:] - phi[:, :1]


def coherence(y_mot: np.ndarray, pattern: np.ndarray) -> np.ndarray:
    """C(t) (T,) in [0, 1]: how closely the motor CPGs keep the relative phases ``pattern`` (11,), rad."""
    if len(y_mot) < 2:
        return np.full(len(y_mot), np.nan)
    return np.abs(np.exp(1j * (relative_phases(y_mot) - pattern)).mean(axis=1))


def pattern_of(y_mot: np.ndarray, time: np.ndarray, window: float = WINDOW) -> np.ndarray:
    """The trained pattern psi^ref (11,), rad: circular means of the reference's relative phases over its last ``window`` s."""
    psi = relative_phases(y_mot)[metrics.tail(time, window)]
    return np.angle(np.exp(1j * psi).mean(axis=0))


def _cycle_min(c: np.ndarray, period_steps: int) -> float:
    """Least mean of ``c`` over one cycle (moving mean of ``period_steps``); NaN when shorter."""
    if len(c) < period_steps or period_steps < 1:
        return float("nan")
    m = np.convolve(c, np.ones(period_steps) / period_steps, mode="valid")
    return float(m.min())


def progress_speed(base: np.ndarray, ref_base: np.ndarray, time: np.ndarray, window: float) -> float:
    """Displacement over the last ``window`` s along the reference's direction of travel there, per second (m/s):
    negative for a robot that slides back down a slope or walks the other way."""
    sel = metrics.tail(time, window)
    t, xy, rxy = time[sel], base[sel, :2], ref_base[sel, :2]
    way = rxy[-1] - rxy[0]
    if len(t) < 2 or not np.linalg.norm(way):
        return float("nan")
    return float(np.dot(xy[-1] - xy[0], way / np.linalg.norm(way)) / (t[-1] - t[0]))


def _unwrapped_yaw(quat: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.radians(metrics.yaw_deg(quat))))


def measures(run: dict, ref: dict, onset: float, status: str, period: float,
             swing_start: dict[int, float]) -> tuple[dict, np.ndarray]:
    """The robustness summary (NAMES) of a scenario run and its C(t) (T,).

    ``run``, ``ref``: arrays of SERIES of the scenario and its reference log (the reference at least as
    long); ``onset``: when the disturbance starts (0 for a changed world); ``status`` the run's."""
    time = np.asarray(run["time"], float)
    nan = float("nan")
    out = dict.fromkeys(NAMES, nan)
    out.update(onset=float(onset), fell=status == "diverged", collapsed=False, steps_cleanly=False)
    steps = len(time)
    if steps < 2:
        return out, np.full(steps, nan)
    dt = float(time[1] - time[0])
    rtime = np.asarray(ref["time"], float)[:steps]
    window = min(WINDOW, max(time[-1] - onset, dt))
    base, rbase = np.asarray(run["robot/base_pos"], float), np.asarray(ref["robot/base_pos"], float)[:steps]
    after = time >= onset - 1e-9
    pattern = pattern_of(ref["motor_cpg/y"][:steps], rtime, window) if "motor_cpg/y" in ref else None
    c = coherence(run["motor_cpg/y"], pattern) if pattern is not None and "motor_cpg/y" in run else np.full(steps, nan)
    low = time >= max(onset, START) - 1e-9
    out["min_torso_height"] = float(base[low, 2].min()) if low.any() else nan
    if out["fell"]:
        out["fall_time"] = float(time[-1] + dt)
        return out, c
    ryaw, yaw = _unwrapped_yaw(ref["robot/quat"][:steps]), _unwrapped_yaw(run["robot/quat"])
    n0 = int(np.argmax(after)) if after.any() else steps - 1
    contact = np.asarray(run["robot/contact"], float)
    phases = metrics.contact_phases(contact, time, 0, window)
    clean = metrics.clean_legs(metrics.steps_per_cycle(contact, time, period, window),
                               metrics.phase_concentration(contact, time, 0, window))
    target = metrics.target_phases(swing_start)
    sel = metrics.tail(time, window)
    height, rheight = float(base[sel, 2].mean()), float(rbase[sel, 2].mean())
    speed, rspeed = metrics.net_speed(base, time, window), metrics.net_speed(rbase, rtime, window)
    progress = progress_speed(base, rbase, time, window)
    out.update(
        net_speed=speed, reference_net_speed=rspeed, progress_speed=progress,
        speed_retained=progress / rspeed if rspeed > 0 else nan,
        forward_speed=metrics.forward_speed(base, metrics.yaw_deg(run["robot/quat"]), time, window),
        straightness=metrics.straightness(base, time, period, window),
        heading_drift=float((yaw[-1] - yaw[n0]) - (ryaw[-1] - ryaw[n0])),
        torso_height=height, reference_torso_height=rheight, collapsed=bool(height < COLLAPSED * rheight),
        gait_phase_error=metrics.gait_phase_error(phases, target, clean),
        gait_phase_error_all_legs=metrics.gait_phase_error(phases, target),
        steps_cleanly=bool(clean.all()),
        coherence=float(np.nanmean(c[sel])) if np.isfinite(c[sel]).any() else nan,
        coherence_min=_cycle_min(c[after], int(round(period / dt))),
        reference_coherence=(float(np.mean(coherence(ref["motor_cpg/y"][:steps], pattern)[sel]))
                             if pattern is not None else nan),
    )
    return out, c


def format_measures(m: dict) -> list[str]:
    """Readable lines of a robustness summary (``cpgctl evaluate <kind>`` prints them)."""
    f = lambda v, fmt=".2f": "nan" if v is None or not np.isfinite(v) else format(v, fmt)  # noqa: E731
    if m.get("fell"):
        return [f"FELL: the robot flipped (diverged) at t = {f(m['fall_time'], '.1f')} s "
                f"(disturbance from {f(m['onset'], '.1f')} s); lowest torso after the onset {f(m['min_torso_height'], '.3f')} m"]
    lines = [
        f"walking (last {WINDOW:.0f} s): {f(100 * m['progress_speed'], '.1f')} cm/s along the undisturbed run's way = "
        f"{f(100 * m['speed_retained'], '.0f')} % of its {f(100 * m['reference_net_speed'], '.1f')} cm/s (net "
        f"{f(100 * m['net_speed'], '.1f')} cm/s in any direction), straightness {f(m['straightness'])}, "
        f"heading drift vs undisturbed {f(m['heading_drift'], '.0f')} deg",
        f"torso {f(100 * m['torso_height'], '.1f')} cm (undisturbed {f(100 * m['reference_torso_height'], '.1f')} cm, "
        f"lowest after the onset {f(100 * m['min_torso_height'], '.1f')} cm)" + ("; COLLAPSED" if m["collapsed"] else ""),
        f"gait phase error {f(m['gait_phase_error'], '.0f')} deg over the clean legs "
        f"({f(m['gait_phase_error_all_legs'], '.0f')} over all; steps cleanly: {'yes' if m['steps_cleanly'] else 'no'}); "
        f"motor CPG phase coherence {f(m['coherence'], '.3f')} (undisturbed {f(m['reference_coherence'], '.3f')}, "
        f"least one-cycle mean {f(m['coherence_min'], '.3f')})",
    ]
    return lines


# --------------------------------------------------------------------------- a scenario's set-up (cpgctl.engine.evaluate)
def onset_of(sc) -> float:
    """When a robustness scenario's disturbance starts: t_damage, t_start, or 0 for a changed world."""
    if sc.kind == "leg-damage":
        return float(sc.damage.t_damage)
    if sc.kind == "sensor-noise":
        return float(sc.noise.t_start)
    return 0.0


class Setup:
    """What ``evaluate`` needs for one robustness scenario: its disturbance, its world (None: the plain robot),
    the log attributes that describe them, and the measures at the end (:meth:`finish`)."""

    def __init__(self, sc, run, time: np.ndarray):
        self.sc, self.run = sc, run
        self.onset = onset_of(sc)
        d, nz = sc.damage, sc.noise
        damage_step = shift_start(time, d.t_damage) if d is not None else 0
        seed = run.training.seed  # the random parts' seed where the scenario gives none
        self.world = World(run.robot, sc, damage_step, seed) if changes_model(sc) else None
        self.seeds = {b: getattr(sc, b).seed if getattr(sc, b).seed is not None else seed
                      for b in ("terrain", "noise") if getattr(sc, b) is not None}
        noise = dict(noisy=cut_sensor_indices(nz.legs), flip_p=nz.flip_probability, delay=nz.delay_steps,
                     noise_from=shift_start(time, nz.t_start), seed=self.seeds["noise"]) if nz is not None else {}
        lock = dict(locked=leg_joints([d.leg]), lock_from=damage_step) if d is not None and d.mode == "locked" else {}
        self.disturbance = RobustnessDisturbance(**noise, **lock) if noise or lock else None

    @property
    def key(self) -> str:
        return self.world.key if self.world is not None else ""

    @property
    def physics(self):
        return self.world.physics if self.world is not None else None

    def attrs(self) -> dict:
        out = {"onset": self.onset, "random_seeds": json.dumps(self.seeds, sort_keys=True)}
        return {**out, **(self.world.attrs() if self.world is not None else {})}

    def finish(self, writer, status: str, reference: dict) -> dict:
        """The measures of the finished run (read back from its log) against ``reference``; writes C(t)."""
        run = {name: writer.file[name][()] for name in SERIES if name in writer.file}
        gait = self.run.gait
        m, c = measures(run, reference, self.onset, status, gait.period, {int(k): v for k, v in gait.swing_start.items()})
        writer.write("evaluation/coherence", c.astype(np.float32), units="1")
        if self.world is not None and self.world.terrain is not None:
            writer.write(TERRAIN_DATASET, self.world.terrain, units="elevation in [0, 1] x hfield size[2] (hfield_data)")
        return m


def report_lines(table) -> list[str]:
    """A short robustness section for ``cpgctl reproduce``'s report from a ``compare_table`` (its robustness rows):
    per scenario and architecture, the mean speed retained (a fallen run counts 0) and the falls, over seeds."""
    head = ["", "## Beyond the paper: robustness scenarios", ""]
    if "robustness_fell" not in table or table["robustness_fell"].isna().all():
        return head + ["No robustness scenario logs in these run folders. Run them with `cpgctl evaluate <kind> --run "
                       "DIR` (docs: guide/robustness.md) or the study "
                       "`cpgctl sweep run research/robustness-study/sweep.yaml`."]
    t = table[table["robustness_fell"].notna()].copy()
    fell = t["robustness_fell"].astype(bool)
    t["kept"] = np.where(fell, 0.0, t["robustness_speed_retained"].astype(float))
    t["fell"] = fell.astype(float)
    arches = list(dict.fromkeys(t["architecture"]))
    lines = head + ["Speed retained over the last 30 s (progress along the undisturbed run's way / its speed; a fallen "
                    "run counts 0), mean over seeds, and the runs that fell.", "",
                    "| scenario | " + " | ".join(arches) + " |", "|---|" + "---|" * len(arches)]
    for name, g in t.groupby("scenario_name", sort=False):
        cells = []
        for a in arches:
            ga = g[g["architecture"] == a]
            cells.append(f"{ga['kept'].mean():.2f} ({int(ga['fell'].sum())}/{len(ga)} fell)" if len(ga) else "")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines
