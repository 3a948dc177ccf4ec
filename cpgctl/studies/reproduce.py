"""The whole paper from one command: train, evaluate, draw, and report each claim (``cpgctl reproduce``).

The reproduction is a fixed set of studies plus a report: batches of trainings (``studies``: the paper's,
the recommended controller's, the gait designs'), each tripod training's scenarios after it, run as tasks
of the sweep engine on Dask (``run_studies``; a local cluster by default, ``--scheduler`` for a cluster),
then the figures of seed 0 and ``OUT/report.md``, drawn from the logs alone. Runs go to
``OUT/<gait>-<architecture>-seed<N>/``. A log that is kept is not made again unless ``force``: a complete
one, or one of a run that fell (deterministic: a result) while its config and code are unchanged; an
interrupted or failed log is redone, as is one that is not what its folder claims (its gait, architecture
or seed are others; a scenario log made from another training than the folder's train.h5). A kept log
made with another config (duration, network) is refused before anything runs. ``OUT`` is locked for the
whole reproduction, each run folder by the task that writes it.
"""

from __future__ import annotations

import dataclasses
import json
import operator
import shutil
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cpgctl import config
from cpgctl.analysis import claims
from cpgctl.analysis import metrics
from cpgctl.store import runfolder
from cpgctl.engine.batch import BATCH
from cpgctl.config import PAPER_SCENARIOS, RunConfig, ScenarioConfig, design_name, load, load_run, read_run_file
from cpgctl.engine.robustness import report_lines as robustness_report
from cpgctl.store.log import LogError, load_arrays
from cpgctl.neuro import matsuoka
from cpgctl.neuro.matsuoka import period, simulate, uv
from cpgctl.neuro.routing import BACK1
from cpgctl.store.runfolder import RunExists
from cpgctl.engine.stop import FolderGone, Stop, gone, writable
from cpgctl.studies.sweep import (SweepError, folder_task, kept_log, new_stop, stop_study, study_client,
                                  train_batch_task)
from cpgctl.analysis.summary import PAPER_OVERLAP, TRIPOD_GROUPS, TrainSummary, stepping_lines

TRAININGS = [("tripod", "proposed"), ("ripple", "proposed"), ("caterpillar", "proposed"),
             ("tripod", "self-sense"), ("tripod", "circ-sense")]
ARCHITECTURES = ("proposed", *(a for a in config.ARCHITECTURES if a != "proposed"))  # the report lists it first
SCENARIOS = list(PAPER_SCENARIOS)  # the paper's protocol (protocol §7), 150 s
#: Beyond the paper: the same scenarios over 600 s, with the front legs lagging (-long) or leading (-lead).
EXTENDED = {"long": ["phase-shift-long", "sensory-cut-long"], "lead": ["phase-shift-lead", "sensory-cut-lead"]}
ALL_SCENARIOS = [*EXTENDED["long"], *EXTENDED["lead"], *SCENARIOS]  # long first: their reference serves all
#: Beyond the paper (issue 13): the robustness scenarios of the report's short table, run on each tripod folder
#: (60 s each, cut to --eval-duration where that is shorter; docs/guide/robustness.md).
ROBUSTNESS = ["rough-terrain", "slope", "leg-damage", "sensor-noise", "payload-heavy"]
#: Fig. 4 / Sec. VI: the coxa weights of back(1) bind to this many limit-cycle segments.
PAPER_SEGMENTS = {"tripod": 2, "caterpillar": 3, "ripple": 6}


def folder_of(out: Path, gait: str, arch: str, seed: int) -> Path:
    return runfolder.default_folder(gait, arch, seed, out)


# --------------------------------------------------------------------------- the studies (run on Dask)
@dataclass(frozen=True)
class Training:
    """One training of the reproduction, its log level, and the scenarios run on its folder once it is trained."""

    run: RunConfig
    folder: Path
    log: str
    scenarios: tuple[ScenarioConfig, ...] = ()


def seed_log(seed: int, log: str) -> str:
    """The log level of a seed's runs: seed 0 always ``full`` (its figures), the others ``log``."""
    return "full" if seed == 0 else log


def short_t_shift(duration: float | None) -> float | None:
    """The scenario's t_shift, or 30 % of a run too short for the default 44.6 s (reduced CI runs)."""
    default = load("scenario", "phase-shift")
    if duration is None or duration >= default.t_shift + 20.0:
        return None
    return round(0.3 * duration, 2)


def robustness_scenario(name: str, duration: float | None) -> ScenarioConfig:
    """The shipped robustness scenario ``name``, at most ``duration`` s long; an onset (t_damage, t_start)
    that would not fall inside the shorter run moves to 30 % of it, as the paper's t_shift does."""
    sc = load("scenario", name)
    if duration is None or duration >= sc.duration:
        return sc
    data = {**sc.model_dump(), "duration": duration}
    for block, field in (("damage", "t_damage"), ("noise", "t_start")):
        if data.get(block) is not None and data[block][field] >= duration:
            data[block] = {**data[block], field: short_t_shift(duration)}
    return ScenarioConfig.model_validate(data)


def scenario_configs(duration: float | None, extras: bool) -> tuple[ScenarioConfig, ...]:
    """The scenarios of a tripod training (``duration``: the scenarios' --eval-duration): the paper's, and with
    ``extras`` those beyond it (600 s, first: their reference serves all; robustness)."""
    from cpgctl.engine.evaluate import resolve_scenario

    names = ALL_SCENARIOS if extras else SCENARIOS
    paper = [resolve_scenario(load("scenario", n).kind, n, duration=duration, t_shift=short_t_shift(duration))
             for n in names]
    return tuple(paper + ([robustness_scenario(n, duration) for n in ROBUSTNESS] if extras else []))


def studies(out: Path, seeds: int, extra: int, duration: float | None, eval_duration: float | None, log: str,
            jobs: int) -> list[list[Training]]:
    """The reproduction as batches of trainings (each of one design and log level): the paper's trainings (seeds
    0..seeds-1; its tripod runs' scenarios after each), then beyond the paper (seeds 0..extra-1) the
    recommended controller's (the paper's two scenarios) and the gait designs' (one batch per design)."""
    def run(gait, arch, seed, **parts):
        return load_run(gait=gait, architecture=arch, seed=seed, duration=duration, **parts)

    paper = [Training(run(gait, arch, seed), folder_of(out, gait, arch, seed), seed_log(seed, log),
                      scenario_configs(eval_duration, seed < extra) if gait == "tripod" else ())
             for seed in range(seeds) for gait, arch in TRAININGS]
    recommended = [Training(run("tripod", arch, seed, config=RECOMMENDED_RUN),
                            folder_of(out / "recommended", "tripod", arch, seed), seed_log(seed, log),
                            scenario_configs(eval_duration, False)) for seed in range(extra) for arch in ARCHITECTURES]
    designs = [[Training(run(gait, "proposed", seed, modulation=modulation, network=network),
                         design_folder(out, gait, modulation, network, seed), seed_log(seed, log)) for seed in range(extra)]
               for gait, modulation, network in GAIT_DESIGNS]
    groups = split(paper, max(jobs, -(-len(paper) // BATCH))) + split(recommended, min(jobs, len(recommended)))
    return [batch for group in groups + designs for batch in by_level(group)]


def split(items: list, n: int) -> list[list]:
    """``items`` dealt into ``n`` groups (every n-th), empty ones left out."""
    return [group for group in (items[i::n] for i in range(n)) if group]


def by_level(group: list[Training]) -> list[list[Training]]:
    """A group of trainings as batches of one log level each."""
    return [[t for t in group if t.log == level] for level in sorted({t.log for t in group})]


def check_kept(trainings: list[Training]) -> None:
    """RunExists (before anything runs) for a kept log of a folder's own run made with another config than the one
    asked for (another duration, network...): it is replaced only with --force. A training of another run (its
    gait, architecture or seed not what its folder claims) is redone, as is a scenario log of another training."""
    for t in trainings:
        path = kept_log(t.folder, runfolder.TRAIN)
        if path is None:
            continue
        attrs = runfolder.read_attrs(path, kind="train")
        if runfolder.identity(attrs) != (t.run.gait.name, t.run.architecture.name, t.run.training.seed):
            continue
        made, want = runfolder.run_of(attrs), json.loads(t.run.to_json())
        if made != want:
            raise RunExists(f"{path} was made with {_other(made, want, made['training']['duration'])}; use --force "
                            f"or another --out")
        for sc in t.scenarios:
            log = kept_log(t.folder, sc.name)
            scenario = runfolder.read_attrs(log) if log is not None else {}
            if scenario.get("train_created") != attrs.get("created") or "scenario" not in scenario:
                continue
            made, want = json.loads(scenario["scenario"]), sc.model_dump(mode="json")
            if made != want:
                raise RunExists(f"{log} was made with {_other(made, want, made.get('duration'))}; use --force or "
                                f"another --out")


def _other(made: dict, want: dict, duration) -> str:
    """What differs between two configs, as the refusal names it."""
    wanted = want["training"]["duration"] if "training" in want else want["duration"]
    if duration != wanted:
        return f"duration {duration:g} s, not {wanted:g} s"
    return "another " + ", ".join(k for k in want if made.get(k) != want[k])


def run_studies(batches: list[list[Training]], *, scheduler: str | None, jobs: int, force: bool,
                root: Path | None = None, physics: str = "mujoco") -> None:
    """Every batch of trainings as a task of the sweep engine (``sweep.train_batch_task``) and each training's
    scenarios after it as another (``sweep.folder_task``), on Dask: a local cluster of ``jobs`` worker processes,
    or the cluster at ``scheduler`` (its workers see OUT, ``root``: its deletion stops them), on ``physics``.
    Progress and one line per task; a log that is kept
    is not made again (a run that fell included: it is a result). SweepError (one line) if a run failed;
    Ctrl-C (KeyboardInterrupt): the running tasks close their logs as interrupted, queued ones do not start;
    OUT (``root``) deleted or made read-only: the same, and SweepError (one line)."""
    with study_client(scheduler, None if scheduler else jobs) as client:
        _run_on(client, batches, force=force, root=root, physics=physics)


def _run_on(client, batches: list[list[Training]], *, force: bool, root: Path | None, physics: str) -> None:
    from distributed import as_completed
    from tqdm import tqdm

    def say(line: str) -> None:
        bar.write(line, file=sys.stderr)

    where = None if root is None else str(Path(root).resolve())
    stop, futures, members, failed = new_stop(), {}, [], []
    made = kept = fell = 0
    bar = tqdm(total=sum(1 + bool(t.scenarios) for b in batches for t in b), desc="reproduce", unit="job",
               file=sys.stderr)
    try:
        for batch in batches:
            runs = [(t.run.to_json(), str(t.folder.resolve())) for t in batch]
            trained = client.submit(train_batch_task, runs, stop, batch[0].log, force, physics, where, pure=False)
            futures[trained] = batch
            for i, t in enumerate(batch):
                if t.scenarios:
                    member = client.submit(operator.getitem, trained, i, pure=False)
                    members.append(member)  # held: Dask cancels a task only while a client wants it
                    # before the trainings still queued: a training's scenarios are the longest tasks
                    futures[client.submit(folder_task, [[sc.model_dump(mode="json") for sc in t.scenarios]],
                                          str(t.folder.resolve()), member, stop, t.log, force, physics, where,
                                          pure=False,
                                          priority=1)] = t
        for fut in as_completed(list(futures)):
            if root is not None and not writable(root):  # the workers see it too (engine.stop) and stop
                raise FolderGone(gone(root))
            what = futures[fut]
            try:
                result = fut.result()
            except Exception as err:  # noqa: BLE001 - a worker lost, cpgctl missing on a worker
                for t in what if isinstance(what, list) else [what]:
                    failed.append(f"{t.folder.name}: {' '.join(str(err).split()) or type(err).__name__}")
                    bar.update(1)
                continue
            if isinstance(what, list):  # a batch of trainings
                for t, r in zip(what, result):
                    kept, made = kept + bool(r.get("kept")), made + (not r.get("kept"))
                    fell += r["status"] == "diverged"
                    say(f"{t.folder.name}: " + (f"training {r['status']}, kept" if r.get("kept") else
                                                f"trained ({r['status']})"))
                    if r["status"] not in ("complete", "diverged"):
                        failed.append(f"{t.folder.name}: training {r['status']}: {r['reason']}")
                    bar.update(1)
                continue
            (point,) = result
            if point["train"]["status"] != "complete":
                say(f"{what.folder.name}: training {point['train']['status']}; no scenarios")
            else:
                say(f"{what.folder.name}: " + ", ".join(_scenario_line(sc, r) for sc, r in
                                                        zip(what.scenarios, point["scenarios"])))
                for sc, r in zip(what.scenarios, point["scenarios"]):
                    kept, made = kept + bool(r.get("kept")), made + (not r.get("kept"))
                    fell += r["status"] == "diverged"
                    if r["status"] not in ("complete", "diverged"):
                        failed.append(f"{what.folder.name}: {r['reason']}")
            bar.update(1)
    except FolderGone as err:  # the running tasks stop, the queued ones are dropped
        Stop(stop).set(client)
        client.cancel([*futures, *members])
        raise SweepError(f"{err}; stopped (the report was not written)") from None
    except KeyboardInterrupt:
        say("reproduce: stopping; running jobs close their logs as interrupted")
        stop_study(client, stop, [f for f in futures if not f.done()])
        client.cancel([*futures, *members])
        raise
    finally:
        bar.close()
    fallen = f"; {fell} of them fell or diverged: a result, kept as such" if fell else ""
    print(f"reproduce: nothing to simulate: {kept} logs complete{fallen}" if not made else
          f"reproduce: {made} runs simulated, {kept} logs kept{fallen}", file=sys.stderr)
    if failed:
        raise SweepError(f"{len(failed)} run(s) did not complete, the first: {failed[0]} (run the same command "
                         f"again to redo them)")


def _scenario_line(sc: ScenarioConfig, row: dict) -> str:
    """How a scenario of a reproduce run ended, as its line says it."""
    status = row["status"]
    if status == "diverged":
        return f"{sc.name} fell" + (" (kept)" if row.get("kept") else "")
    if status != "complete":
        return f"{sc.name} {status}"
    return f"{sc.name} kept" if row.get("kept") else f"{sc.name} {row['summary']['final_error']:.1f} deg"


# --------------------------------------------------------------------------- claims (from logs only)
@dataclass(frozen=True)
class Claim:
    """One row of the report: the claim, what the paper says, the value measured in the logs (in
    ``unit``) and whether the claim holds (None: a description, not a pass / fail claim)."""

    claim: str
    paper: str
    measured: float
    unit: str
    holds: bool | None


@dataclass(frozen=True)
class ClaimOverSeeds:
    """A claim over seeds: seed 0's row, the mean and spread of the measured value and the rate
    ("k/n" seeds) at which it holds (None for a description)."""

    first: Claim
    mean: float
    std: float
    rate: str | None


def _summary_text(path: Path) -> str:
    attrs = runfolder.read_attrs(path)
    if "summary" not in attrs:
        raise LogError(f"{path}: status '{attrs.get('status')}', has no summary")
    return attrs["summary"]


def _summary(path: Path) -> dict:
    return json.loads(_summary_text(path))


def _scenario_summary(folder: Path, name: str) -> dict:
    """The summary of the scenario log ``name`` that the run keeps (``kept_log``): complete, or diverged where the
    robot fell (a result: its final error is NaN, which the claims count as the highest error, ``analysis.claims``);
    LogError naming ``<name>.h5`` when there is none."""
    return _summary(kept_log(folder, name) or folder / f"{name}.h5")


def _train_summary(path: Path) -> TrainSummary:
    """The log's training summary."""
    return TrainSummary.from_json(_summary_text(path))


def training_claims(folder: Path, gait: str) -> list[Claim]:
    """Claims of Sec. V-A/B (and Fig. 4, 6) measured in one training log."""
    s = _train_summary(folder / "train.h5")
    rows = []
    for kind, (lo, hi) in PAPER_OVERLAP.items():
        if gait == "tripod":
            value = s.overlap[kind].min
            rows.append(Claim(claim=f"{gait}: final {kind} overlap within the paper's bound (min >= {lo})",
                             paper=f"[{lo}, {hi}]", measured=value, unit="", holds=value >= lo))
    arrays, attrs = load_arrays(folder / "train.h5", ["time", "motor_cpg/y", "sensory_cpg/y", "weights/sensory_m"])
    dt, period_s = float(attrs["dt"]), json.loads(attrs["config"])["gait"]["period"]
    tail = metrics.tail(arrays["time"], 50.0)
    periods = matsuoka.cpg_periods(arrays["motor_cpg/y"][tail], dt)
    if gait == "tripod":
        rows.append(Claim(claim="tripod: motor CPGs lock to the gait period T = 2.23 s (max |T_j - T|)",
                         paper="T0 ~ T = 2.23 s", measured=float(np.nanmax(np.abs(periods - period_s))), unit="s",
                         holds=bool(np.nanmax(np.abs(periods - period_s)) < 0.01)))
    # Fig. 4: the coxa weights of back(1) bind to as many segments as there are distinct coxa power strokes
    steps = int(round(period_s / dt))
    cycle = metrics.cycle_of(arrays["sensory_cpg/y"][:, BACK1], steps)
    final = arrays["weights/sensory_m"][-1, BACK1]  # (12, 4)
    n_seg = metrics.count_segments(metrics.binding_phases(final[:6], cycle))
    rows.append(Claim(claim=f"{gait}: coxa weights m_back(1),coxa(k) bind to {PAPER_SEGMENTS[gait]} segments (Fig. 4)",
                     paper=str(PAPER_SEGMENTS[gait]), measured=n_seg, unit="", holds=n_seg == PAPER_SEGMENTS[gait]))
    lo, hi = metrics.STEPS_PER_CYCLE
    rows.append(Claim(claim=f"{gait}: steps cleanly, every leg {lo:g}-{hi:g} touch-downs per cycle with phase "
                            f"concentration R >= {metrics.MIN_CONCENTRATION:g} (beyond the paper, issue 15)",
                     paper="not stated", measured=int(sum(s.clean_legs)), unit="of 6 legs clean",
                     holds=s.steps_cleanly))
    rows.append(Claim(claim=f"{gait}: touch-down phase error to the {gait} pattern over the clean legs",
                     paper="not stated", measured=s.gait_phase_error, unit="deg", holds=None))
    if gait == "tripod":
        sim = metrics.cosine_similarity(final)
        within, between = metrics.group_similarity(sim[:6, :6], list(TRIPOD_GROUPS))
        rows.append(Claim(claim="tripod: coxa weights similar within {1,6,3} / {2,5,4}, dissimilar across (Fig. 4b)",
                         paper="within > across", measured=within - between, unit="(within - across)",
                         holds=within > between))
        walks = claims.walks(s.net_speed, s.straightness, s.tripod_spread, s.tripod_antiphase, s.steps_cleanly)
        rows.append(Claim(claim="tripod: the robot walks the tripod gait at the end of training (>= 5 cm/s, "
                                "straightness >= 0.8, steps cleanly, groups within 30 deg and >= 150 deg apart)",
                         paper="walks", measured=100 * s.net_speed, unit="cm/s net", holds=bool(walks)))
        rows.append(Claim(claim="tripod: touch-down spread within a tripod group <= 30 deg",
                         paper="in phase", measured=s.tripod_spread, unit="deg", holds=s.tripod_spread <= 30))
        rows.append(Claim(claim="tripod: the two tripod groups >= 150 deg apart",
                         paper="anti-phase", measured=s.tripod_antiphase, unit="deg",
                         holds=s.tripod_antiphase >= 150))
    else:
        rows.append(Claim(claim=f"{gait}: walks poorly (slower than tripod; paper: unbalanced, inefficient)",
                         paper="poor", measured=100 * s.net_speed, unit="cm/s net", holds=None))
    return rows


def sync_claims(out: Path, seed: int, names: list[str] = SCENARIOS, pre_shift: bool = True) -> list[Claim]:
    """Fig. 8 claims from the three tripod architectures' logs of the scenarios ``names``
    (a phase-shift and a sensory-cut scenario, in that order)."""
    final = {}
    threshold = {}
    label = dict(zip(SCENARIOS, names))
    for arch in ARCHITECTURES:
        for kind, name in label.items():
            s = _scenario_summary(folder_of(out, "tripod", arch, seed), name)
            final[arch, kind] = s["final_error"]
            threshold[kind] = load("scenario", name).recovery_threshold
    holds = claims.holds(final, threshold)  # one definition with cpgctl sweep report (cpgctl.analysis.claims)
    rows = []
    for kind, key in zip(SCENARIOS, ("proposed_lowest_ps", "proposed_lowest_sc")):
        best = claims.lowest(final, kind) or "a tie"
        rows.append(Claim(claim=f"{kind}: proposed ends with the lowest pose error (Fig. 8d-e)", paper="proposed",
                         measured=final["proposed", kind], unit=f"deg (lowest: {best})", holds=holds[key]))
    th = threshold["phase-shift"]
    rows.append(Claim(claim=f"phase-shift: self-sense fails (final error >= {th:g} deg)", paper="fails",
                     measured=final["self-sense", "phase-shift"], unit="deg", holds=holds["self_fails_ps"]))
    rows.append(Claim(claim=f"phase-shift: circ-sense recovers (final error < {th:g} deg)", paper="recovers",
                     measured=final["circ-sense", "phase-shift"], unit="deg", holds=holds["circ_recovers_ps"]))
    th = threshold["sensory-cut"]
    rows.append(Claim(claim=f"sensory-cut: circ-sense fails (final error >= {th:g} deg)", paper="fails",
                     measured=final["circ-sense", "sensory-cut"], unit="deg", holds=holds["circ_fails_sc"]))
    for arch in ARCHITECTURES:
        for kind in SCENARIOS if pre_shift else []:
            s = _scenario_summary(folder_of(out, "tripod", arch, seed), kind)
            rows.append(Claim(claim=f"{kind}: error just before t_shift ~ 0 ({arch})", paper="0",
                             measured=s["pre_shift_error"], unit="deg", holds=s["pre_shift_error"] < 1e-6))
    if names != SCENARIOS:
        for kind, name in label.items():
            rows = [dataclasses.replace(r, claim=r.claim.replace(f"{kind}:", f"{name}:", 1)) for r in rows]
    return rows


def intrinsic_period_claim() -> Claim:
    y = simulate(np.array([0.1, 0.0, 0.0, 0.0]), np.zeros(20000), load("network", "paper").matsuoka, 0.01)
    t0 = period(uv(y[5000:])[0], 0.01)
    return Claim(claim="Matsuoka CPG intrinsic period T0 at the paper's parameters (Euler, dt = 0.01)",
                paper="T0 ~ 2.23 s", measured=t0, unit="s", holds=abs(t0 - 2.22) <= 0.01)


def all_claims(out: Path, seed: int) -> list[Claim]:
    rows = [intrinsic_period_claim()]
    for gait, arch in TRAININGS:
        if arch == "proposed":
            rows += training_claims(folder_of(out, gait, arch, seed), gait)
    return rows + sync_claims(out, seed)


def aggregate(per_seed: list[list[Claim]]) -> list[ClaimOverSeeds]:
    """One row per claim: rate over seeds, mean and spread of the measured value."""
    rows = []
    for i, first in enumerate(per_seed[0]):
        values = np.array([float(rs[i].measured) for rs in per_seed])
        holds = [rs[i].holds for rs in per_seed]
        with warnings.catch_warnings():  # NaN on every seed (no clean leg) is a NaN mean, not a warning
            warnings.simplefilter("ignore", RuntimeWarning)
            mean, std = float(np.nanmean(values)), float(np.nanstd(values))
        rows.append(ClaimOverSeeds(first, mean, std,
                                   None if holds[0] is None else f"{sum(bool(h) for h in holds)}/{len(holds)}"))
    return rows


def _fmt(v: float) -> str:
    return f"{v:.4g}" if isinstance(v, (int, float, np.floating)) and np.isfinite(v) else str(v)


def claims_table(rows: list[ClaimOverSeeds], seeds: int) -> list[str]:
    """Markdown table of claims: measured value and holds, or over seeds a rate with mean and spread."""
    if seeds == 1:
        lines = ["| claim | paper | measured | holds |", "|---|---|---|---|"]
        for r in rows:
            c = r.first
            holds = "n/a" if c.holds is None else ("yes" if c.holds else "**no**")
            lines.append(f"| {c.claim} | {c.paper} | {_fmt(c.measured)} {c.unit} | {holds} |")
        return lines
    lines = ["| claim | paper | measured (mean ± std) | holds (seeds) |", "|---|---|---|---|"]
    for r in rows:
        c = r.first
        lines.append(f"| {c.claim} | {c.paper} | {_fmt(r.mean)} ± {_fmt(r.std)} {c.unit} | {r.rate or 'n/a'} |")
    return lines


def extended_claims(out: Path, seed: int) -> list[Claim]:
    return [row for names in EXTENDED.values() for row in sync_claims(out, seed, names, pre_shift=False)]


def seeds_text(n: int) -> str:
    return f"{n} (0..{n - 1})" if n > 1 else "1 (0)"


def write_report(out: Path, seeds: int, figures: list[Path], wall: float, extra: int | None = None) -> Path:
    """The report of seeds 0..seeds-1, the sections beyond the paper over seeds 0..extra-1 (default all)."""
    from cpgctl.engine.evaluate import compare_table

    extra = seeds if extra is None else extra
    per_seed = [all_claims(out, s) for s in range(seeds)]
    extended = [extended_claims(out, s) for s in range(extra)]
    lines = ["# cpgctl reproduction report", "",
             "Neurodynamic Sensory-Motor Phase Binding for Multi-Legged Walking Robots, reproduced on the MuJoCo "
             "hexapod. Every number below is read from the logs in this folder.", "",
             f"Seeds: {seeds_text(seeds)}; the sections beyond the paper: {seeds_text(extra)}. "
             f"Wall time of this reproduction: {wall / 60:.1f} min.", "",
             "## The paper's claims (the protocol of docs/protocol.md §7: 150 s scenarios, Delta = T/4)", ""]
    lines += claims_table(aggregate(per_seed), seeds)
    lines += ["", "## Beyond the paper: synchronisation over 600 s", "",
              "The same scenarios run for 600 s, with the front legs lagging by T/4 (`-long`, as the paper's "
              "protocol) or leading by T/4 (`-lead`, Delta = 3T/4). At the paper's coupling (lambda2 = 0.05) the "
              "sensory CPGs take about a minute to re-lock to a shifted sensor, and the motor CPGs, whose free "
              "period (2.217 s) is shorter than the gait's (2.23 s), re-synchronise over minutes, faster towards "
              "a lead than a lag.", ""]
    lines += claims_table(aggregate(extended), extra)
    table = compare_table([folder_of(out, "tripod", a, s) for s in range(seeds) for a in ARCHITECTURES])
    # the scenarios beyond the paper over seeds 0..extra-1 only (a folder may keep more from an earlier call)
    table = table[(table["seed"] < extra) | table["scenario_name"].isin(SCENARIOS)].reset_index(drop=True)
    runfolder.write_text(out / "compare.csv", table.to_csv(index=False))
    pivot = table.pivot_table(index="scenario_name", columns="architecture", values="final_error",
                              aggfunc=["mean", "std"] if seeds > 1 else "mean")
    title = "## Final pose error, degrees (mean over the last 20 s" + (
        "; mean and std over seeds)" if seeds > 1 else ")")
    over = [] if extra == seeds else [f"The paper's scenarios over seeds {seeds_text(seeds)}, the others over "
                                      f"{seeds_text(extra)}.", ""]
    lines += ["", title, "", *over, "```", pivot.round(2).to_string(), "```", "", "Every run: `compare.csv`."]
    lines += robustness_report(table)  # beyond the paper (issue 13): the robustness logs found in these folders
    lines += ["", "## Training summaries", ""]
    for s in range(seeds):
        for gait, arch in TRAININGS:
            sm = _train_summary(folder_of(out, gait, arch, s) / "train.h5")
            minima = " / ".join(f"{sm.overlap[kind].min:.3f}" for kind in PAPER_OVERLAP)
            lines.append(f"- {gait}/{arch}, seed {s}: net {100 * sm.net_speed:.1f} cm/s, straightness "
                         f"{sm.straightness:.2f}, torso {100 * sm.torso_height:.1f} cm, overlap min {minima}")
            lines += [f"  - {line}" for line in stepping_lines(sm, gait)]
    lines += ["", "## Figures (seed 0)", ""]
    for fig in figures:
        if fig.suffix in (".png", ".svg"):
            caption = fig.with_suffix(".txt")
            text = caption.read_text().strip() if caption.is_file() else fig.stem
            lines += [f"![{fig.stem}]({fig.relative_to(out)})", "", f"*{text}*", ""]
    runfolder.write_text(out / "claims.json", json.dumps([[dataclasses.asdict(c) for c in rows] for rows in per_seed],
                                                         indent=1, default=float))
    path = out / "report.md"
    runfolder.write_text(path, "\n".join(lines) + "\n")
    return path


# --------------------------------------------------------------------------- beyond the paper: gaits that walk
#: Issue 15: (gait, modulation, network) of each gait design trained beside the paper's configs on the phantomx
#: (docs/guide/gaits.md; research/gait-study/README.md); a design's gait file is named
#: after the paper's gait it changes (ripple-short-retraction: the ripple), which ``paper_gait`` reads.
#: Issue 23: the designs are the recommended run files (configs/run/): the tripod's with the recommended network
#: and modulation, the ripple's and the caterpillar's the walking designs of issue 15.
RECOMMENDED_RUNS = ("recommended-tripod", "recommended-ripple", "recommended-caterpillar")


def _design(run_file: str) -> tuple[str, str, str]:
    """(gait, modulation, network) names of a run file."""
    _, parts = read_run_file(run_file)
    return parts["gait"], parts["modulation"], parts["network"]


GAIT_DESIGNS = [_design(name) for name in RECOMMENDED_RUNS]


def design_folder(out: Path, gait: str, modulation: str, network: str, seed: int) -> Path:
    """The run folder of a gait design's training (``GAIT_DESIGNS``): ``<gait>-phantomx-<modulation>-<network>-seed<N>``."""
    return out / "designs" / f"{gait}-{design_name('phantomx', modulation)}-{network}-seed{seed}"


def paper_gait(gait: str) -> str:
    """The paper's gait that a design's gait file changes: the name before its first '-'."""
    return gait.split("-")[0]


def add_gait_designs(report: Path, out: Path, seeds: int) -> None:
    """Append to the report a table of the walking and stepping of every design of GAIT_DESIGNS (proposed
    architecture, seeds 0..seeds-1, trained by the reproduction into
    ``OUT/designs/<gait>-phantomx-<modulation>-<network>-seed<N>/``) beside the paper's configs, from their logs."""
    lines = ["", "## Beyond the paper: gaits that walk (issue 15)", "",
             "Each gait design (docs/guide/gaits.md; research/gait-study/README.md) beside the paper's configs, over "
             "the last 50 s of training: a leg is clean at 0.9-1.1 touch-downs per cycle with R >= 0.9.", ""]
    for gait, modulation, network in GAIT_DESIGNS:
        for seed, folder in enumerate(design_folder(out, gait, modulation, network, s) for s in range(seeds)):
            for name, what, path in ((gait, f"{design_name('phantomx', modulation)} / {network}", folder / "train.h5"),
                                     (paper_gait(gait), "phantomx / paper (the paper's)",
                                      folder_of(out, paper_gait(gait), "proposed", seed) / "train.h5")):
                if not path.is_file():
                    lines.append(f"- {name}, {what}, seed {seed}: no complete log")
                    continue
                sm = _train_summary(path)
                r = [v for v in sm.phase_concentration if not np.isnan(v)]
                lines.append(
                    f"- {name}, {what}, seed {seed}: net {100 * sm.net_speed:.2f} cm/s (along its heading "
                    f"{100 * sm.forward_speed:.2f}: negative walks backward), straightness "
                    f"{sm.straightness:.2f}, {sum(sm.clean_legs)} of 6 legs clean (touch-downs per cycle "
                    f"{' / '.join(f'{v:.2f}' for v in sm.steps_per_cycle)}, least R "
                    f"{min(r, default=float('nan')):.2f}), phase error {sm.gait_phase_error:.1f} deg, torso "
                    f"roll within {sm.roll_max:.1f} deg, pitch within {sm.pitch_max:.1f} deg, overlap minima "
                    f"{' / '.join(f'{sm.overlap[k].min:.3f}' for k in PAPER_OVERLAP)}")
    lines += design_figures(out)
    runfolder.write_text(report, report.read_text() + "\n".join(lines) + "\n")


def design_claims(out: Path, seeds: int) -> list[list[Claim]]:
    """The training claims of the ripple's and the caterpillar's designs (``GAIT_DESIGNS``) per seed of 0..seeds-1
    whose design trainings are all complete, named as the paper's gait's claims."""
    designs = [(paper_gait(g), [design_folder(out, g, r, n, s) for s in range(seeds)]) for g, r, n in GAIT_DESIGNS
               if paper_gait(g) != "tripod"]
    return [[c for gait, folders in designs for c in training_claims(folders[s], gait)] for s in range(seeds)
            if all((folders[s] / "train.h5").is_file() for _, folders in designs)]


def answer_lines(paper: list[list[Claim]], recommended: list[list[list[Claim]]]) -> list[str]:
    """The report's first table (issue 23): each claim of the paper side by side for the paper's configuration and
    the recommended run files (``RECOMMENDED_RUNS``; ``recommended``: sets of claims per seed, e.g. the tripod's and
    the other designs'): seeds on which it holds / seeds run, and the mean measured value; '-' where the
    recommended side has no value."""
    theirs = {r.first.claim: r for per_seed in recommended if per_seed for r in aggregate(per_seed)}
    lines = ["## The answer: the paper's claims, its configuration beside the recommended one", "",
             f"Paper: the paper's configs over seeds {seeds_text(len(paper))}. Recommended: `cpgctl train --config "
             f"{RECOMMENDED_RUN}` (the Fig. 8 claims from its three architectures) and, for the ripple and the "
             f"caterpillar, {' and '.join(f'`{n}`' for n in RECOMMENDED_RUNS[1:])} (configs/run/, "
             "research/recommended/README.md), over the seeds of the sections beyond the paper. Each cell: seeds on "
             "which the claim holds / seeds run (mean measured value). The sections below give every value.", "",
             "| claim | paper says | paper's configuration | recommended |", "|---|---|---|---|"]

    def cell(r: ClaimOverSeeds | None) -> str:
        return "-" if r is None or r.rate is None else f"{r.rate} ({_fmt(r.mean)} {r.first.unit})"

    for claim, r in {r.first.claim: r for r in aggregate(paper)}.items():
        if r.rate is None or "just before t_shift" in claim:
            continue
        lines.append(f"| {claim} | {r.first.paper} | {cell(r)} | {cell(theirs.get(claim))} |")
    return lines + [""]


def lead_with_answer(report: Path, lines: list[str]) -> None:
    """Put ``lines`` (``answer_lines``) first in the report, before the paper's claims."""
    text = report.read_text()
    head, sep, rest = text.partition("## The paper's claims")
    runfolder.write_text(report, head + "\n".join(lines) + "\n" + sep + rest)


def design_figures(out: Path) -> list[str]:
    """Seed 0's gait designs drawn (issue 15, item 4) into ``OUT/designs/figures/``: Fig. 3 with the gaits walked
    by the designs beside the paper's configs, Fig. 4 of the designs, and each design's ``figures/walk.mp4``;
    the report lines that show them. A figure whose logs are missing or too lean is one line saying so."""
    from cpgctl.figures import draw
    from cpgctl.figures.common import find_runs
    from cpgctl.figures.fig2_robot import write_walk_video
    from cpgctl.store.log import LogError

    designs = [design_folder(out, gait, modulation, network, 0) for gait, modulation, network in GAIT_DESIGNS]
    designs = [d for d in designs if (d / "train.h5").is_file()]
    paper = [folder_of(out, gait, "proposed", 0) for gait in dict.fromkeys(g for g, _ in TRAININGS)]
    paper = [d for d in paper if (d / "train.h5").is_file()]
    lines = ["", "### The gaits walked (seed 0)", ""]
    if not designs:
        return lines + ["- no complete seed-0 training of a design: no figures"]
    drawn = []
    for n, dirs in (("3", designs + paper), ("4", designs)):  # beside the paper's figures, not over them
        try:
            drawn += draw(dirs, figures=[n], into=out / "designs" / "figures")
        except LogError as err:  # e.g. a design kept from a call at --log summary: Fig. 4 needs full or compact
            lines.append(f"- fig{n}: not drawn ({err})")
    for fig in drawn:
        caption = fig.with_suffix(".txt").read_text().strip()
        lines += [f"![designs {fig.stem}]({fig.resolve().relative_to(out.resolve())})", "", f"*{caption}*", ""]
    for d in designs:
        try:
            video = write_walk_video(find_runs([d])[0], d / "figures" / "walk.mp4")
            lines.append(f"- video of {d.name}: `{video.resolve().relative_to(out.resolve())}` (the last 8 s of training)")
        except LogError as err:
            lines.append(f"- video of {d.name}: not written ({err})")
    return lines


# --------------------------------------------------------------------------- orchestration
EXTRA_SEEDS = 5
"""Seeds of the sections beyond the paper by default (at most --seeds): the 600 s synchronisation and the
robustness scenarios, the gait designs and the recommended controller cost about four times the paper's own
runs per seed, so that 20 seeds of the paper fit in 20 minutes on 2 cores (docs/performance.md)."""


def extra_seeds(seeds: int, extra: int | None) -> int:
    """The seeds of the sections beyond the paper: ``extra``, by default ``min(seeds, EXTRA_SEEDS)``."""
    return min(seeds, EXTRA_SEEDS) if extra is None else extra


def reproduce(out: Path, seeds: int = 1, duration: float | None = None, eval_duration: float | None = None,
              jobs: int = 2, force: bool = False, log: str = "summary", extra: int | None = None,
              scheduler: str | None = None, physics: str = "mujoco") -> Path:
    """The reproduction's studies (``studies``) on Dask (``run_studies``: a local cluster of ``jobs`` worker
    processes, or the cluster at ``scheduler``), then its figures and report from the logs. Seed 0's logs at
    ``full``, the other seeds' at ``log`` (docs/guide/logs.md: 20 seeds in a few GB). The paper's claims over seeds
    0..seeds-1, the sections beyond the paper over 0..extra-1 (``extra_seeds``)."""
    import time

    start = time.perf_counter()
    extra = extra_seeds(seeds, extra)
    if not 1 <= extra <= seeds:
        raise ValueError(f"extra seeds: must be between 1 and seeds ({seeds}), got {extra}")
    out = Path(out)
    with runfolder.FolderLock(out):
        batches = studies(out, seeds, extra, duration, eval_duration, log, jobs)
        if not force:
            check_kept([t for batch in batches for t in batch])
        run_studies(batches, scheduler=scheduler, jobs=jobs, force=force, root=out, physics=physics)
        runs_wall = time.perf_counter() - start
        where = f"in {jobs} processes" if scheduler is None else f"on {scheduler}"
        return write_reproduction(out, seeds, extra, start, runs_wall, where)


def write_reproduction(out: Path, seeds: int, extra: int, start: float, runs_wall: float, where: str) -> Path:
    """The figures of seed 0 and ``OUT/report.md``, from the logs alone (the sections beyond the paper
    appended); its wall-time line counts from ``start``, ``runs_wall`` of it for the runs."""
    import time

    from cpgctl.figures import draw

    fig_dir = out / "figures"
    fig_dir.mkdir(exist_ok=True)
    dirs = [folder_of(out, g, a, 0) for g, a in TRAININGS]
    figures = []
    for path in map(Path, draw(dirs)):
        run = path.parent.parent.name  # per-run figures (2, 5, 6) are drawn into each run's figures/
        name = path.name if path.parent.resolve() == fig_dir.resolve() or run not in [d.name for d in dirs] \
            else f"{path.stem}-{run}{path.suffix}"
        target = fig_dir / name
        if path.resolve() != target.resolve():
            shutil.copy2(path, target)
            if path.with_suffix(".txt").is_file():
                shutil.copy2(path.with_suffix(".txt"), target.with_suffix(".txt"))
        if "-" not in target.stem or target.stem.endswith("tripod-proposed-seed0"):
            figures.append(target)
    paper_wall = time.perf_counter() - start
    report = write_report(out, seeds, sorted(figures), paper_wall, extra)
    add_gait_designs(report, out, extra)
    recommended = add_recommended_section(out, report, extra)
    lead_with_answer(report, answer_lines([all_claims(out, s) for s in range(seeds)],
                                          [recommended, design_claims(out, extra)]))
    wall = time.perf_counter() - start  # the report's wall time is the whole call's, the sections beyond the paper included
    head = f"Wall time of this reproduction: {paper_wall / 60:.1f} min."
    runfolder.write_text(report, report.read_text().replace(
        head, f"Wall time of this reproduction: {wall / 60:.1f} min ({runs_wall / 60:.1f} min for the runs of every "
              f"section {where}, {(paper_wall - runs_wall) / 60:.1f} min for the paper's figures and "
              f"claims, the rest for the other sections' reports, figures and videos).", 1))
    return report


# --------------------------------------------------------------------------- beyond the paper: issue 12
#: The network config the synchronisation search recommends (research/synchronisation-search/README.md, issue 12).
RECOMMENDED = "recommended"
#: The recommended tripod (issue 23, research/recommended/README.md): its modulation and ``RECOMMENDED``, one run file.
RECOMMENDED_RUN = "recommended-tripod"


def add_recommended_section(out: Path, report: Path, seeds: int) -> list[list[Claim]]:
    """Beyond the paper (issue 12, item 5; issue 23): the tripod's three architectures trained from the run file
    ``RECOMMENDED_RUN`` into ``OUT/recommended/tripod-<architecture>-seed<N>/`` (by the reproduction's studies),
    each through the paper's two scenarios (150 s, front legs lagging by T/4): its own Fig. 8
    (``OUT/recommended/figures/``) and its claims appended to ``report`` as a section of their own, from
    their logs. The paper's parameters stay the default and are reported above it as measured. Returns its
    claims per seed whose three trainings are complete (``answer_lines``)."""
    import time

    from cpgctl.figures import draw

    start = time.perf_counter()
    base = out / "recommended"
    folders = {(arch, seed): folder_of(base, "tripod", arch, seed) for seed in range(seeds) for arch in ARCHITECTURES}
    failed = [f"{folder.name}: training not complete, no scenarios" for folder in folders.values()
              if not (folder / "train.h5").is_file()]  # a diverged training: reported, its seed has no claims
    done = [s for s in range(seeds) if all((folders[a, s] / "train.h5").is_file() for a in ARCHITECTURES)]
    figures = [Path(p) for p in draw([folders[a, 0] for a in ARCHITECTURES], figures=["8"])] if 0 in done else []
    per_seed = [training_claims(folders["proposed", s], "tripod") + sync_claims(base, s) for s in done]
    finals = {(a, kind): np.array([_scenario_summary(folders[a, s], kind)["final_error"] for s in done],
                                  dtype=float) for a in ARCHITECTURES for kind in SCENARIOS}
    lines = ["", f"## Beyond the paper: the recommended controller (`configs/run/{RECOMMENDED_RUN}.yaml`)", "",
             f"Issue 23 / research/recommended/README.md: its modulation `configs/modulation/{RECOMMENDED}.yaml` and its "
             f"network `configs/network/{RECOMMENDED}.yaml` (issue 12 / research/synchronisation-search/README.md): "
             "the paper's network with the threshold of eq. (10) moved onto "
             "each sensory RBF activation (theta 0.5), the motor CPGs coupled linearly and more strongly (lambda1 0, "
             "lambda2 0.3) and the sensory CPGs more strongly (lambda2 0.3); its modulation (a femur "
             "peak threshold, so that every leg steps once per cycle, and a longer coxa stroke). The tripod's three "
             "architectures are trained from the run file (the paper's training) and run through the same two "
             "scenarios as the paper's claims above (front legs lagging by T/4); the proposed architecture's "
             "training claims come from its own training. research/recommended/README.md gives its checks on "
             "held-out seeds and why the femur rest stays at +20 deg.", "",
             f"Runs: `recommended/tripod-<architecture>-seed<N>/`; extra cost: {len(folders)} trainings and "
             f"{len(folders) * len(SCENARIOS)} scenarios (`cpgctl reproduce` runs them in its worker processes beside "
             f"the paper's; logs already there are kept, not redone; {(time.perf_counter() - start) / 60:.1f} min of "
             f"wall time in this section); at the default durations per seed 3 x 400 s of training and 3 x 450 s of "
             f"reference and scenarios, against the paper's 5 x 400 s and 3 x 450 s (3 x 3300 s with the 600 s "
             f"scenarios).", ""]
    lines += [f"- {line}" for line in failed] + ([""] if failed else [])
    if per_seed:
        lines += claims_table(aggregate(per_seed), len(done))
    lines += ["", "Final pose error, degrees (mean over the last 20 s; mean ± std over the seeds whose robot did not "
              "fall, and how many fell):", "", "```", f"{'':12s}" + "".join(f"{a:>22s}" for a in ARCHITECTURES)]
    for kind in SCENARIOS:
        cells = []
        for a in ARCHITECTURES:
            v = finals[a, kind]
            up, fell = v[np.isfinite(v)], int((~np.isfinite(v)).sum())
            cell = (f"{up.mean():.2f} ± {up.std():.2f}" if len(up) else "") + (f" ({fell} fell)" if fell else "")
            cells.append(f"{cell:>22s}")
        lines.append(f"{kind:12s}" + "".join(cells))
    lines.append("```")
    lines += ["", "### Its Fig. 8 (seed 0)", ""]
    for fig in figures:
        caption = fig.with_suffix(".txt")
        text = caption.read_text().strip() if caption.is_file() else fig.stem
        lines += [f"![recommended {fig.stem}]({Path(fig).resolve().relative_to(out.resolve())})", "", f"*{text}*", ""]
    runfolder.write_text(report, report.read_text() + "\n".join(lines) + "\n")
    return per_seed
