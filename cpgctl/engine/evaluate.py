"""Synchronisation scenarios (Sec. V-C, Fig. 8; protocol §7) on a trained run folder.

Protocol
--------
* **Frozen weights.** Every evaluation run uses eta = 0: the RBF weights are the trained ones
  and do not change.
* **Start state.** Every evaluation run (the reference and each scenario) starts from the same
  state: the trained weights *and* CPG states of ``train.h5``'s ``final_state`` (full
  precision), with the commanded angles p reset to the resting pose (``Modulation.p_rest``, the
  standing pose) and the robot reset to its standing pose (``Hexapod.reset``). The CPGs
  therefore start on their trained limit cycles, phase-locked among themselves, while the
  robot starts still and standing; the controller picks the walk up within a few cycles, long
  before t_shift. Resetting p and the robot (rather than restoring the final walking pose, which
  the training log does not hold in full: no velocities, no contacts) makes the start exactly
  reproducible from the log.
* **Reference** (the paper's p^force): an undisturbed run of that controller from that start
  state, written to ``DIR/reference.h5`` (kind ``reference``). It is derived data: made once per
  run folder and reused by every scenario, remade only when it is missing, not complete,
  shorter than the scenario, or made from another start (its ``fingerprint`` attribute hashes
  the run config, the start state, the robot model, the MuJoCo version and the source of the
  modules that compute the loop, so a retrained run or changed physics/controller code remakes
  it). Like every log it is written as ``reference.running.h5`` and renamed when complete; the
  evaluation holds the folder's lock, so no other writer sees half a reference. It keeps a snapshot of
  its full state (physics and controller) every ``snapshot.SNAPSHOT_EVERY`` seconds.
* **Shared prefix.** A scenario is the reference run until its disturbance first acts (step n0 - 1,
  whose forced p[n0] is the shifted one). It starts from the reference's last snapshot before that, its
  log's rows before the snapshot copied from the reference log; its log equals, dataset for dataset, the
  log of the same scenario run from t = 0 (tests/test_snapshot.py). Robustness scenarios, runs with
  frequency adaptation and a reference whose log lacks the scenario's series (another log level) run
  from t = 0 (``shared_start``).
* **Scenario.** The joints coxa(k), femur(k) of the forced legs (k in ``forced_legs``) replay
  the reference: after the controller step t their commanded angle p[t+1] is overwritten with
  p^ref(t+1 - Delta [t+1 >= t_shift]) (the reference log's ``control/p``, float64); the other
  legs stay under the controller. Delta > 0 delays the forced legs (they replay the reference
  Delta late); the config allows Delta >= 0 only, so an advance by A is given as Delta = T - A
  (e.g. 3T/4 for a T/4 advance; the reference is periodic after its start transient). Before
  t_shift the replay equals what the controller commands anyway (the loop is deterministic), so
  the pose error is 0 there by construction. For the
  sensory cut, leg k in ``cut_legs`` reads touch(k) = desc(k) = back(k) = 0 from t_shift on (the
  controller, including the touch gating of eq. 5, sees the cut sensors; the log's
  ``sensors/x`` holds what the controller saw).
* **Targets.** The logged d^e, d^f are the gait's targets on the training clock continued past
  the end of training (time t_train + t), i.e. in the phase the controller was trained to; with
  eta = 0 they have no effect on the run.
* **Pose error** e(t) (degrees): RMS over the coxa and femur joints of ``error_legs`` of
  p_j(t) - p^ref_j(t - Delta [t >= t_shift]) (``metrics.shifted_reference``, ``pose_error``).
  Summary: mean e over the last 20 s (after t_shift), the recovery time
  on the cycle (``metrics.cycle_recovery_time``: the first time after t_shift from which the RMS of e
  over one gait period stays below the scenario's threshold to the end), and the mean e over the 5 s before
  t_shift (~0 by construction; a larger value means the reference does not match the run).

Each scenario writes ``DIR/<kind>.h5`` with the step datasets of ``train.h5`` (no weights),
``evaluation/error`` (T,) and ``evaluation/p_ref_shifted`` (T, 12), and its summary as the JSON
attribute ``summary``. An existing scenario log is only replaced with ``force``, and only by a
complete one (a run that stops is kept as ``<name>.<status>.h5``); a scenario name never replaces
``train.h5``, ``reference.h5`` or any file that is not a scenario log.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from cpgctl.engine import robustness, snapshot
from cpgctl.analysis import metrics
from cpgctl.store import runfolder
from cpgctl.neuro import adaptation
from cpgctl.config import (
    ALL_SCENARIO_KINDS, ARCHITECTURES, ROBUSTNESS_KINDS, ConfigError, RunConfig, ScenarioConfig, check_scenario, joint_names, load, validate,
)
from cpgctl.neuro.controller import ControllerState, PhaseController
from cpgctl.engine.disturbance import _TIME_EPS, ScenarioDisturbance, cut_sensor_indices, leg_joints, shift_start
from cpgctl.robot.hexapod import Hexapod
from cpgctl.robot.world import check_physics as check_world_physics
from cpgctl.store.log import LogError, LogWriter, decode_attrs, load_arrays, open_log, read_status
from cpgctl.engine.batch import Job, run_jobs
from cpgctl.engine.loop import Member
from cpgctl.engine.stop import Stop
from cpgctl.neuro.modulation import Modulation
from cpgctl.engine.reference import REFERENCE_LOG, fingerprint, load_reference, reference_ok
from cpgctl.neuro.routing import routing_matrix, unbound_joints
from cpgctl.store.runfolder import check_free, read_state
from cpgctl.store.schema import EVALUATION_SERIES, step_series
from cpgctl.engine.train import TRAIN_LOG, log_attrs, make_hexapod

SCENARIOS = ALL_SCENARIO_KINDS
FINAL_WINDOW = metrics.FINAL_WINDOW
PRE_SHIFT_WINDOW = 5.0
"""Seconds before t_shift over which the pre-shift error is averaged (~0 by construction)."""


ProgressFactory = Callable[[int, str], Callable[[int], None]]


# --------------------------------------------------------------------------- inputs
@dataclass
class TrainedRun:
    """What an evaluation needs from a run folder."""

    folder: Path
    run: RunConfig
    attrs: dict
    final_state: ControllerState
    train_steps: int


def load_trained(run_dir: Path) -> TrainedRun:
    """The config, attributes and final state of a complete ``train.h5``; LogError (one line) otherwise."""
    folder = Path(run_dir)
    path = folder / TRAIN_LOG
    if not path.is_file():
        partial = runfolder.find_log(folder, runfolder.TRAIN)
        if partial is not None:
            raise LogError(f"{path}: no complete training ({partial.name} is '{read_status(partial)}'; "
                           f"train it again: cpgctl train --out {folder})")
        raise LogError(f"{path}: no such log (train the run first: cpgctl train --out {folder})")
    status = read_status(path)
    if status is None:
        raise LogError(f"{path}: not a readable HDF5 log")
    with open_log(path, kind="train") as f:
        attrs = decode_attrs(f.attrs)  # a 0.1 log's config in this layout
        steps = int(f["time"].shape[0]) if "time" in f else 0
    if status != "complete":
        raise LogError(f"{path}: training is '{status}', not complete (retrain with cpgctl train --force)")
    try:
        run = RunConfig.from_json(attrs["config"])
    except (KeyError, ValueError):
        raise LogError(f"{path}: has no valid 'config' attribute") from None
    state = read_state(path, "final_state")
    return TrainedRun(folder, run, attrs, state, steps)


def resolve_scenario(kind: str, scenario: str | Path | None = None, delta: float | None = None,
                     t_shift: float | None = None, duration: float | None = None) -> ScenarioConfig:
    """The scenario config (shipped one of ``kind`` by default) with the command-line overrides applied."""
    if kind not in SCENARIOS:
        raise ConfigError(f"scenario kind '{kind}': must be one of {', '.join(SCENARIOS)}")
    base = load("scenario", scenario if scenario is not None else kind)
    source = f"scenario '{scenario if scenario is not None else kind}'"
    if base.kind != kind:
        raise ConfigError(f"{source}: is a '{base.kind}' scenario, not '{kind}'")
    overrides = {k: v for k, v in (("delta", delta), ("t_shift", t_shift), ("duration", duration)) if v is not None}
    if not overrides:
        return base
    where = f"{source} with the command-line options"
    try:
        return validate("scenario", {**base.model_dump(), **overrides}, where)
    except ConfigError as err:  # a bad option is named as the user typed it: --delta, --t-shift, --duration
        field, _, message = str(err).removeprefix(f"{where}: ").partition(": ")
        if field in overrides:
            raise ConfigError(f"--{field.replace('_', '-')}: {message}") from None
        raise


def start_state(trained: TrainedRun, modulation: Modulation) -> ControllerState:
    """The evaluation start: trained weights and CPG states, p at the resting pose."""
    state = trained.final_state.copy()
    state.p = modulation.p_rest.astype(np.float64).copy()
    return state


def make_controller(run: RunConfig, state: ControllerState, omega: float | None = None,
                    frozen: bool = False) -> PhaseController:
    """``omega``: the trained frequency factor of a run with frequency adaptation (else None); ``frozen``:
    it stays there (follow and Hebbian gains 0: omega + dt 0, exactly; scenario ``omega: frozen``)."""
    modulation = Modulation.from_config(run.modulation)
    net = run.network
    if frozen and net.adaptation.enabled:
        frozen_rule = net.adaptation.model_copy(update={"follow_gain": 0.0, "hebbian_gain": 0.0})
        net = net.model_copy(update={"adaptation": frozen_rule})
    return PhaseController(net, routing_matrix(run.architecture), modulation, state.copy(),
                           None if omega is None else np.array([omega]))


def _close_progress(bar) -> None:
    if bar is not None and hasattr(bar, "close"):
        bar.close()


class _Logged:
    """One frozen-weight run from the evaluation start into ``DIR/<name>.h5`` (``<name>.<status>.h5``
    if it does not complete), as a batch job; ``result`` is (path, status, steps) once it stopped."""

    def __init__(self, trained: TrainedRun, hexapod: Hexapod, name: str, kind: str, attrs: dict, n_steps: int,
                 disturbance: ScenarioDisturbance | None,
                 finish: Callable[[LogWriter, str, int, np.ndarray], dict] | None = None, log: str = "full",
                 frozen: bool = False, snapshot_every: int | None = None, start: snapshot.Snapshot | None = None,
                 physics: str = "mujoco"):
        run = trained.run
        self.name, self.finish, self.result, self.fault = name, finish, None, None
        self.start, self.p_before = start, None  # a scenario from a snapshot of the reference: its rows before it
        self.physics = physics  # physics.KINDS
        self.world = None  # a robustness scenario's changed world (cpgctl.robot.world.World)
        controller = make_controller(run, start_state(trained, Modulation.from_config(run.modulation)),
                                     adaptation.trained_omega(trained.attrs), frozen)
        self.net = run.network
        self.series = series = step_series(log, kind)
        self.reference = trained.folder / REFERENCE_LOG
        self.writer = runfolder.new_log(trained.folder, name, kind,
                                        {**log_attrs(run, hexapod, {"log_level": log}, physics), **attrs}, series)
        member = Member(self.writer, series, n_steps, disturbance=disturbance, keep_p=True, finish=self.stopped,
                        start=start, snapshot_every=snapshot_every)
        self.job = Job(run, controller, member, offset=trained.train_steps)

    def write_prefix(self) -> None:
        """A run from a snapshot: the rows before it, the reference's (the same run up to there), into its log."""
        if self.start is not None and self.p_before is None:
            self.p_before = snapshot.copy_prefix(self.reference, self.writer, self.series, self.start.step)

    def stopped(self, outcome) -> None:
        status, extra = "failed", {}
        if self.p_before is not None and outcome.p is not None:  # p of every step, from step 0
            outcome.p = np.concatenate([self.p_before, outcome.p])
        try:
            if outcome.snapshots:
                snapshot.write(self.writer, outcome.snapshots)
            if outcome.omega is not None:  # frequency adaptation: omega over the run
                self.writer.flush()
                extra = adaptation.write_omega(self.writer, outcome.omega, self.net)
            if self.finish is not None:
                self.writer.flush()
                extra |= self.finish(self.writer, outcome.status, outcome.steps, outcome.p)
            status = outcome.status
        except LogError as err:
            self.fault = err
        finally:
            self.close(status, outcome.steps, **extra)

    def close(self, status: str, steps: int = 0, **extra) -> None:
        if self.result is None:
            path, status = runfolder.close_log(self.writer, self.name, status, **extra)
            self.result = (path, status, steps)

    def checked(self) -> tuple[Path, str, int]:
        """The result; LogError naming the partial log kept if the run failed (a full disk)."""
        path, status, _ = self.result
        if self.fault is not None or status == "failed":
            raise LogError(f"{self.fault or path}; the log so far is kept as {path} (status failed)")
        return self.result


def run_logged(runs: list[_Logged], progress=None, nthread: int | None = None,
               world=None, stop: Stop | None = None) -> list[tuple[Path, str, int]]:
    """Run evaluation runs together as one batch (on their physics, of ``world``, default the plain robot:
    batch.run_jobs); logs of runs that did not stop close as interrupted (failed on a full disk); ``stop``
    (cpgctl.engine.stop) stops them."""
    status = "interrupted"
    try:
        for r in runs:
            r.write_prefix()
        run_jobs([r.job for r in runs], progress=progress, nthread=nthread, physics=runs[0].physics, world=world,
                 stop=stop)
    except LogError:
        status = "failed"
        raise
    finally:
        for r in runs:
            r.close(status)
    return [r.checked() for r in runs]


def _run_logged(trained: TrainedRun, hexapod: Hexapod, name: str, kind: str, attrs: dict, n_steps: int,
                disturbance: ScenarioDisturbance | None, progress_factory: ProgressFactory | None,
                desc: str, finish: Callable[[LogWriter, str, int, np.ndarray], dict] | None = None,
                log: str = "full", frozen: bool = False, snapshot_every: int | None = None,
                physics: str = "mujoco", stop: Stop | None = None) -> tuple[Path, str, int]:
    """One frozen-weight run (a batch of one); returns (path, status, steps)."""
    bar = progress_factory(n_steps, desc) if progress_factory is not None else None
    try:
        (result,) = run_logged([_Logged(trained, hexapod, name, kind, attrs, n_steps, disturbance, finish, log,
                                        frozen, snapshot_every, physics=physics)], bar, stop=stop)
    finally:
        _close_progress(bar)
    return result


# --------------------------------------------------------------------------- reference
def ensure_reference(trained: TrainedRun, hexapod: Hexapod, n_steps: int,
                     progress_factory: ProgressFactory | None = None, log: str = "full",
                     physics: str = "mujoco", stop: Stop | None = None) -> tuple[np.ndarray, bool, str]:
    """p^ref (n_steps, 12), float64, from ``DIR/reference.h5``, making it if needed (the caller holds
    the folder's lock); (p_ref, reused, fingerprint)."""
    path = trained.folder / REFERENCE_LOG
    state = start_state(trained, Modulation.from_config(trained.run.modulation))
    fp = fingerprint(trained.run, state, hexapod.mjcf_xml, physics)
    reused = reference_ok(path, n_steps, fp)
    if not reused:
        dt = trained.run.network.dt
        attrs = {
            "fingerprint": fp,
            "duration": n_steps * dt,
            "train_log": str(trained.folder / TRAIN_LOG),
            "train_created": str(trained.attrs.get("created", "")),
            "start": "final_state of train.h5, p at p_rest, robot standing; eta = 0, undisturbed",
        }
        kept, status, steps = _run_logged(
            trained, hexapod, runfolder.REFERENCE, "reference", attrs, n_steps, None, progress_factory,
            f"reference {trained.run.architecture.name} seed {trained.run.training.seed}", log=log,
            frozen=True, stop=stop,  # frequency adaptation: the undisturbed run keeps the trained omega (its rhythm)
            # the scenarios start from its snapshots (no run with frequency adaptation: the loop does not restore it;
            # none on MuJoCo Warp, whose state rows are not MuJoCo C's: its scenarios run from t = 0)
            snapshot_every=None if trained.run.network.adaptation.enabled or physics != "mujoco" else snapshot.every(dt),
            physics=physics,
        )
        if status != "complete":
            raise LogError(
                f"{path}: the undisturbed reference run {status} after {steps} steps "
                f"({steps * dt:.1f} s), kept as {kept.name}; this controller cannot be evaluated"
            )
    return load_reference(path, n_steps), reused, fp


def reference_fingerprint(run_dir: Path) -> str:
    """The fingerprint that the reference of the folder's ``train.h5`` has when made now (a scenario log keeps
    its reference's as ``reference_fingerprint``): a log whose fingerprint is another was made otherwise."""
    trained = load_trained(run_dir)
    state = start_state(trained, Modulation.from_config(trained.run.modulation))
    return fingerprint(trained.run, state, make_hexapod(trained.run).mjcf_xml)


# --------------------------------------------------------------------------- scenario
@dataclass
class ScenarioSummary:
    """The numbers of one scenario log (docs/protocol.md), stored as its JSON attribute ``summary``.

    Errors in degrees, times in seconds; NaN where the run did not complete (final error, recovery)
    or a window is empty."""

    scenario: str
    scenario_name: str
    architecture: str
    gait: str
    seed: int
    status: str
    duration: float
    t_shift: float
    delta: float
    recovery_threshold: float
    forced_legs: list[int]
    cut_legs: list[int]
    error_legs: list[int]
    final_error: float
    recovery_time: float
    pre_shift_error: float
    peak_error: float
    unbound_joints: list[str]
    robustness: dict | None = None
    """The measures of a robustness scenario (cpgctl.engine.robustness.NAMES); None for the paper's kinds."""

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def from_json(cls, text: str, source: Path | str = "log") -> "ScenarioSummary":
        """LogError naming ``source`` when the text is not a scenario summary."""
        try:
            data = json.loads(text)
            return cls(**{f.name: data[f.name] for f in fields(cls) if f.name in data or f.name != "robustness"})
        except (TypeError, KeyError, ValueError):
            raise LogError(f"{source}: has no valid scenario summary (rerun it with --force)") from None


@dataclass
class ScenarioResult:
    path: Path
    status: str
    steps: int
    summary: ScenarioSummary
    reference_reused: bool


def scenario_summary(error: np.ndarray, time: np.ndarray, scenario: ScenarioConfig, run: RunConfig,
                     status: str, unbound: list[str]) -> ScenarioSummary:
    """The numbers of docs/protocol.md for one scenario log."""
    n0 = shift_start(time, scenario.t_shift)
    after = np.arange(len(time)) >= n0
    pre = (time >= scenario.t_shift - PRE_SHIFT_WINDOW - _TIME_EPS) & ~after
    complete = status == "complete"
    final = metrics.mean_last(error[after], time[after], FINAL_WINDOW) if complete and after.any() else float("nan")
    recovery = (
        metrics.cycle_recovery_time(error, time, scenario.t_shift, scenario.recovery_threshold, run.gait.period)
        if complete and after.any() else float("nan")
    )
    return ScenarioSummary(
        scenario=scenario.kind,
        scenario_name=scenario.name,
        architecture=run.architecture.name,
        gait=run.gait.name,
        seed=run.training.seed,
        status=status,
        duration=float(len(time) * run.network.dt),
        t_shift=scenario.t_shift,
        delta=scenario.delta,
        recovery_threshold=scenario.recovery_threshold,
        forced_legs=list(scenario.forced_legs),
        cut_legs=list(scenario.cut_legs),
        error_legs=list(scenario.error_legs),
        final_error=float(final),
        recovery_time=float(recovery),
        pre_shift_error=float(np.mean(error[pre])) if pre.any() else float("nan"),
        peak_error=float(np.max(error[after])) if after.any() else float("nan"),
        unbound_joints=unbound,
    )


def evaluate(run_dir: Path, kind: str, scenario: str | Path | None = None, delta: float | None = None,
             t_shift: float | None = None, duration: float | None = None, force: bool = False,
             progress_factory: ProgressFactory | None = None, log: str = "full",
             physics: str = "mujoco") -> ScenarioResult:
    """Run one synchronisation scenario on a trained run folder; writes ``DIR/<scenario name>.h5``
    (``phase-shift.h5``, ``sensory-cut.h5`` for the shipped ones), holding the folder's lock."""
    sc = resolve_scenario(kind, scenario, delta, t_shift, duration)
    return evaluate_many(run_dir, [sc], force=force, progress_factory=progress_factory, log=log, physics=physics)[0]


def evaluate_many(run_dir: Path, scenarios: list[ScenarioConfig], *, force: bool = False,
                  progress_factory: ProgressFactory | None = None, log: str = "full",
                  nthread: int | None = None, physics: str = "mujoco", stop: Stop | None = None) -> list[ScenarioResult]:
    """Several scenarios of one trained run folder as one batch (their reference made first, alone, if
    needed), holding the folder's lock; ``nthread`` physics threads (default: one per core) of ``physics``
    (``physics.KINDS``); ``stop`` (cpgctl.engine.stop) stops every run of it, each log closed as interrupted."""
    if not Path(run_dir).is_dir():
        raise LogError(f"{Path(run_dir) / TRAIN_LOG}: no such log (train the run first: cpgctl train --out {run_dir})")
    for sc in scenarios:
        check_scenario(sc, load_trained(run_dir).run)  # a mistake in the inputs writes nothing, not even the lock
        check_world_physics(physics, sc)
    with runfolder.FolderLock(run_dir):
        prepared = [_evaluate_locked(Path(run_dir), sc.kind, sc, force, progress_factory, log, physics, stop)
                    for sc in scenarios]
        run = prepared[0][0].job.run
        groups: dict[tuple, list[_Logged]] = {}  # one physics batch per world (a changed model cannot share one)
        for r, _ in prepared:  # and per start step (one loop runs its members from one step)
            groups.setdefault((r.world.key if r.world else "", r.start.step if r.start else 0), []).append(r)
        try:
            for group in groups.values():
                longest = max(r.job.member.n_steps for r in group)
                desc = ", ".join(r.name for r in group) + f" {run.architecture.name} seed {run.training.seed}"
                bar = progress_factory(longest, desc) if progress_factory is not None else None
                try:
                    run_logged(group, progress=bar, nthread=nthread, world=group[0].world, stop=stop)
                finally:
                    _close_progress(bar)
        finally:
            for r, _ in prepared:
                r.close("interrupted")
        return [result() for _, result in prepared]


def shared_start(trained: TrainedRun, run: RunConfig, sc: ScenarioConfig, setup, n0: int,
                 series: dict) -> snapshot.Snapshot | None:
    """The snapshot of the reference a scenario starts from, or None (it runs from t = 0).

    The scenario is the reference run (same controller, start, model, frozen weights) until its disturbance first
    acts: the forced joints' p[n0] is set after step n0 - 1, the sensors are cut from step n0. So it starts from the
    reference's last snapshot at or before step n0 - 1, its rows before that copied from the reference log (which
    must hold its series). A robustness scenario runs from t = 0: a changed world differs from the start, and sensor
    noise or a locked leg carry state from t = 0 (the delay ring); so does a run with frequency adaptation (its
    omega filters are not in a snapshot)."""
    if setup is not None or run.network.adaptation.enabled or n0 < 2:
        return None
    path = trained.folder / REFERENCE_LOG
    start = snapshot.latest(path, n0 - 1)
    return start if start is not None and snapshot.holds(path, series, start.step) else None


def _evaluate_locked(run_dir: Path, kind: str, sc: ScenarioConfig, force: bool,
                     progress_factory: ProgressFactory | None, log: str,
                     physics: str = "mujoco", stop: Stop | None = None) -> tuple["_Logged", Callable[[], ScenarioResult]]:
    trained = load_trained(run_dir)
    run = trained.run
    check_scenario(sc, run)  # again: train.h5 may have been replaced before the lock was taken
    path = runfolder.check_scenario_target(trained.folder, sc.name)
    check_free(path, force)
    dt = run.network.dt
    n_steps = int(round(sc.duration / dt))
    time = np.arange(n_steps) * dt
    hexapod = make_hexapod(run)  # one robot for the reference and the scenario
    mjcf_matches = trained.attrs.get("mjcf") == hexapod.mjcf_xml
    if not mjcf_matches and trained.attrs.get("mjcf") is not None:
        warnings.warn(f"{trained.folder / TRAIN_LOG}: the robot model differs from the one it was trained on", stacklevel=2)

    setup, given = None, sc
    if sc.kind == "period-change":  # the reference time-scaled from t_shift (cpgctl.neuro.adaptation)
        n_ref = adaptation.reference_steps(n_steps, dt, sc.t_shift, sc.period_factor)
        p_ref, reused, fp = ensure_reference(trained, hexapod, n_ref, progress_factory, log=log, physics=physics,
                                             stop=stop)
        p_target = adaptation.scaled_reference(p_ref, time, sc.t_shift, sc.period_factor, dt)
    else:
        p_ref, reused, fp = ensure_reference(trained, hexapod, n_steps, progress_factory, log=log, physics=physics,
                                             stop=stop)
        if sc.kind in ROBUSTNESS_KINDS:  # no replay: the pose error is against the undisturbed run from the onset
            setup = robustness.Setup(sc, run, time)
            sc = sc.model_copy(update={"t_shift": setup.onset, "delta": 0.0})
            reference = load_arrays(trained.folder / REFERENCE_LOG, list(robustness.SERIES), kind="reference")[0]
        p_target = metrics.shifted_reference(p_ref, time, sc.t_shift, sc.delta, dt)
    n0 = shift_start(time, sc.t_shift)
    cut = cut_sensor_indices(sc.cut_legs)
    disturbance = ScenarioDisturbance(p_target, leg_joints(sc.forced_legs), cut, n0) if setup is None else setup.disturbance
    error_joints = leg_joints(sc.error_legs)
    names = joint_names()
    unbound = [names[j] for j in unbound_joints(routing_matrix(run.architecture), cut)] if cut else []

    attrs = {
        "t_shift": sc.t_shift,
        "delta": sc.delta,
        "forced_legs": np.asarray(sc.forced_legs, dtype=np.int64),
        "cut_legs": np.asarray(sc.cut_legs, dtype=np.int64),
        "error_legs": np.asarray(sc.error_legs, dtype=np.int64),
        "recovery_threshold": sc.recovery_threshold,
        "scenario": json.dumps(given.model_dump(mode="json"), sort_keys=True),  # as given (a sweep reuses it by this)
        "scenario_name": sc.name,
        "train_log": str(trained.folder / TRAIN_LOG),
        "train_created": str(trained.attrs.get("created", "")),
        "train_mjcf_matches": mjcf_matches,
        "reference_log": str(trained.folder / REFERENCE_LOG),
        "reference_fingerprint": fp,
        **(setup.attrs() if setup is not None else {}),
    }
    for key in ("cpgctl_version",):
        if key in trained.attrs:
            attrs[f"train_{key}"] = trained.attrs[key]
    holder: dict = {}

    def finish(writer: LogWriter, status: str, steps: int, p: np.ndarray) -> dict:
        err = metrics.pose_error(p, p_target[:steps], error_joints)  # p in float64 whatever the log level
        writer.write("evaluation/error", err, units="degrees", joints=np.asarray(error_joints))
        if "evaluation/p_ref_shifted" in EVALUATION_SERIES[log]:
            writer.write("evaluation/p_ref_shifted", p_target[:steps], units="degrees")
        summary = scenario_summary(err, time[:steps], sc, run, status, unbound)
        if setup is not None:
            summary.robustness = setup.finish(writer, status, reference)
        holder["summary"] = summary
        return {"summary": summary.to_json()}

    logged = _Logged(trained, hexapod, sc.name, kind, attrs, n_steps, disturbance, finish, log, sc.omega == "frozen",
                     start=shared_start(trained, run, sc, setup, n0, step_series(log, kind)) if physics == "mujoco"
                     else None, physics=physics)
    logged.world = setup.world if setup is not None else None

    def result() -> ScenarioResult:
        path, status, steps = logged.result
        return ScenarioResult(path, status, steps, holder["summary"], reused)

    return logged, result


# --------------------------------------------------------------------------- reports
def _fmt(v: float, unit: str = "") -> str:
    return "nan" if v is None or not np.isfinite(v) else f"{v:.2f}{unit}"


def format_scenario_summary(s: ScenarioSummary) -> list[str]:
    """Two or three readable lines of a scenario summary."""
    legs = "legs " + ",".join(str(k) for k in s.error_legs)
    head = (
        f"{s.scenario}: {s.gait}/{s.architecture} seed {s.seed}, Delta {s.delta:.4g} s "
        f"from t = {s.t_shift:.4g} s, {s.duration:.4g} s run ({s.status})"
    )
    before = "" if s.pre_shift_error is None or not np.isfinite(s.pre_shift_error) else \
        f"before the {'onset' if s.robustness is not None else 'shift'} {s.pre_shift_error:.2g}, "
    err = (
        f"pose error (deg RMS, {legs}): {before}"
        f"peak {_fmt(s.peak_error)}, final (last {FINAL_WINDOW:.0f} s) {_fmt(s.final_error)}"
    )
    rec = s.recovery_time
    if rec is None or not np.isfinite(rec):
        rec_line = f"recovery (RMS over a cycle < {s.recovery_threshold:.3g} deg to the end): never"
    else:
        rec_line = f"recovery (RMS over a cycle < {s.recovery_threshold:.3g} deg to the end): {rec:.2f} s after the shift"
    if s.unbound_joints:
        rec_line += f"; joints without sensory entrainment: {', '.join(s.unbound_joints)}"
    if s.robustness is not None:
        head = (f"{s.scenario_name} ({s.scenario}): {s.gait}/{s.architecture} seed {s.seed}, disturbed from "
                f"t = {s.t_shift:.4g} s, {s.duration:.4g} s run ({s.status})")
        return [head, *robustness.format_measures(s.robustness), err]
    return [head, err, rec_line]


COMPARE_COLUMNS = ["scenario", "scenario_name", "architecture", "gait", "seed", "delta", "duration",
                   "final_error", "recovery_time", "pre_shift_error"]


def scenario_logs(folder: Path) -> list[Path]:
    """The complete scenario logs of a run folder (any scenario name, no partial logs but a robustness run that fell,
    ``<name>.diverged.h5``, when there is no complete one), shipped kinds' order first."""
    found = []
    for path in sorted(Path(folder).glob("*.h5")):
        fell = path.name.endswith(".diverged.h5")  # a robustness run whose robot fell is a result (none complete)
        if runfolder.is_partial(path) and not (fell and not (path.parent / path.name.replace(".diverged", "")).exists()):
            continue
        try:
            with open_log(path) as f:
                kind = f.attrs.get("kind")
        except LogError:
            continue
        if kind in SCENARIOS and (not fell or kind in ROBUSTNESS_KINDS):
            found.append((SCENARIOS.index(kind), path.stem != kind, path.stem.removesuffix(".diverged"), path))
    return [p for *_, p in sorted(found)]


def compare_table(run_dirs: list[Path]) -> pd.DataFrame:
    """One row per scenario log x run folder, ordered by scenario, architecture, gait, seed.

    LogError naming the log for one without a summary, whose summary is not of its gait,
    architecture and seed, or made from another training than the folder's train.h5."""
    rows = []
    for run_dir in run_dirs:
        folder = Path(run_dir)
        found = False
        train_path = folder / TRAIN_LOG
        train_attrs = runfolder.read_attrs(train_path, kind="train") if train_path.is_file() else None
        for path in scenario_logs(folder):
            found = True
            attrs = runfolder.read_attrs(path)
            text = attrs.get("summary")
            if text is None:
                raise LogError(f"{path}: status '{attrs.get('status')}', has no summary (rerun it with --force)")
            if train_attrs is not None:  # (a folder of scenario logs alone is taken as it is, as by the figures)
                runfolder.check_scenario_of_training(path, attrs, train_attrs)
            s = ScenarioSummary.from_json(text, path)
            runfolder.check_identity(path, attrs, gait=s.gait, architecture=s.architecture, seed=s.seed,
                                     what="its summary")
            rows.append({**{c: getattr(s, c) for c in COMPARE_COLUMNS},
                         **{f"robustness_{k}": v for k, v in (s.robustness or {}).items()}})
        if not found:
            raise LogError(f"{folder}: no scenario logs (run cpgctl evaluate phase-shift --run {folder})")
    extra = [c for c in robustness.COLUMNS if any(c in r for r in rows)]  # robustness scenarios' measures
    table = pd.DataFrame(rows, columns=COMPARE_COLUMNS + extra)
    if table.empty:
        return table
    order = {name: i for i, name in enumerate(ARCHITECTURES)}  # Fig. 8 a, b, c; other names follow alphabetically
    table["_s"] = table["scenario"].map({k: i for i, k in enumerate(SCENARIOS)})
    table["_a"] = table["architecture"].map(lambda a: order.get(a, len(order)))
    table = table.sort_values(["_s", "scenario_name", "_a", "architecture", "gait", "seed"]).drop(columns=["_s", "_a"])
    for col in ("delta", "duration", "final_error", "recovery_time", "pre_shift_error"):
        table[col] = table[col].astype(float)
    return table.reset_index(drop=True)
