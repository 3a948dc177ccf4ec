"""Generated inputs (issue 24.4): config files, run files, sweep files and command-line options built by
hypothesis from the shipped ones with one part made hostile (wrong types, NaN and infinities, huge and negative
numbers, unknown and duplicate keys, odd encodings, names that collide with reserved logs). Every case either
validates (and would run) or is one line naming the file or option, exit 2; never a traceback, never a file
changed. Seeded (derandomize), in-process, and nothing simulates: where a command would start work, a stub
stops it first (``Ran``)."""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from cpgctl.cli.errors import one_line
from cpgctl.config import ConfigError, load, shipped

SETTINGS = settings(derandomize=True, deadline=None, database=None, max_examples=60,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

RESERVED = ["train", "reference", "train.partial", "Reference.x", "TRAIN", "results", "sweep", "sweep-times",
            "config", "robot", "scenarios", "../train", "a/b", "", " ", ".", "-x", "x" * 200]
NUMBERS = st.sampled_from([0, 1, -1, 3, 2**31, 2**32, 2**63, 10**30, -10**30]) | st.integers(-5, 20) | st.floats(
    allow_nan=True, allow_infinity=True) | st.sampled_from([float("nan"), float("inf"), -float("inf"), 1e308, -0.0, 5e-324])
TEXT = st.text(max_size=12) | st.sampled_from(RESERVED + ["phase-shift", "tripod", "1e-3", "0x10", ".nan", "~", "yes"])
SCALARS = st.none() | st.booleans() | NUMBERS | TEXT
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(TEXT, inner, max_size=3),
                      max_leaves=6)
ENCODINGS = ["utf-8", "utf-8-sig", "utf-16", "latin-1", "nul", "crlf", "truncated", "duplicate"]


class Ran(Exception):
    """Raised by the stub that replaces the work of a command: the inputs validated, the command would run."""


def stop(*_args, **_kwargs):
    raise Ran


def encode(text: str, how: str) -> bytes:
    """The YAML text as a file: one of ENCODINGS (``duplicate`` repeats the first top-level key)."""
    if how == "nul":
        return text.replace(":", ":\x00", 1).encode()
    if how == "crlf":
        return text.replace("\n", "\r\n").encode()
    if how == "truncated":
        return text[: len(text) // 2].encode()
    if how == "duplicate":
        first = next((line for line in text.splitlines() if line and not line[0].isspace()), "a: 1")
        return (text + first + "\n").encode()
    if how == "latin-1":
        return ("# réglé\n" + text).encode("latin-1", errors="replace")
    return text.encode(how)


def mutate(data, path: list, value, action: str):
    """``data`` with the key at ``path`` (followed as far as it exists) replaced, deleted, or given a sibling."""
    node = data
    for key in path[:-1]:
        if isinstance(node, dict) and key in node and isinstance(node[key], (dict, list)):
            node = node[key]
        elif isinstance(node, list) and isinstance(key, int) and node and isinstance(node[key % len(node)], (dict, list)):
            node = node[key % len(node)]
    key = path[-1]
    if isinstance(node, list):
        if node:
            node[key % len(node) if isinstance(key, int) else 0] = value
        return data
    if action == "delete":
        node.pop(key, None)
    elif action == "unknown":
        node[f"{key}_unknown"] = value
    else:
        node[key] = value
    return data


def paths(data, prefix=()) -> list[list]:
    """Every key path of a nested mapping (list entries by index)."""
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else []
    for key, value in items:
        out.append([*prefix, key])
        out += paths(value, (*prefix, key))
    return out


def assert_one_line(err: BaseException | str, *names: str) -> None:
    text = str(err)
    assert "\n" not in text.strip() and "Traceback" not in text, text
    assert any(n in text for n in names), (names, text)


def snapshot(folder: Path) -> dict:
    return {p: p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@contextlib.contextmanager
def argv(args: list[str]):
    old = sys.argv
    sys.argv = ["cpgctl", *args]
    try:
        yield
    finally:
        sys.argv = old


def cli(args: list[str]) -> tuple[int | str, str]:
    """``cpgctl ARGS`` in this process, as the console script runs it (usage mistakes one line too):
    (exit code, or 'ran' where the stubbed work was reached; stderr)."""
    from cpgctl.cli.app import main

    err = io.StringIO()
    with argv(args), contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            main()
        except Ran:
            return "ran", err.getvalue()
        except SystemExit as done:
            return done.code, err.getvalue()
    return 0, err.getvalue()


def assert_ran_or_one_line(code, stderr: str, *names: str) -> None:
    event("ran" if code == "ran" else f"exit {code}")  # --hypothesis-show-statistics: how many cases got through
    assert "Traceback" not in stderr, stderr
    if code == "ran":
        return
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("error: "), (code, stderr)
    assert any(n in lines[0] for n in names), (names, lines[0])


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("properties")


# --------------------------------------------------------------------------- config files
KINDS = ["gait", "architecture", "robot", "network", "training", "scenario"]


@st.composite
def config_files(draw):
    kind = draw(st.sampled_from(KINDS))
    base = load(kind, draw(st.sampled_from(shipped(kind)))).model_dump(mode="json")
    path = draw(st.sampled_from(paths(base) + [["name"], ["x"]]))
    data = mutate(json.loads(json.dumps(base)), path, draw(VALUES), draw(st.sampled_from(["replace", "delete", "unknown"])))
    return kind, encode(yaml.safe_dump(data, allow_unicode=True), draw(st.just("utf-8") | st.sampled_from(ENCODINGS)))


@SETTINGS
@given(case=config_files())
def test_a_config_file_loads_or_is_one_line(folder, case):
    kind, raw = case
    path = folder / f"{kind}.yaml"
    path.write_bytes(raw)
    try:
        load(kind, path)
    except ConfigError as err:
        assert_one_line(one_line(str(err)), str(path))  # as the CLI prints it (cli.errors.fail)
    assert path.read_bytes() == raw


# --------------------------------------------------------------------------- run files and train options
OPTION_NUMBERS = st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e400", "3", "2.5", "1e-300", "abc", "", "4294967296",
                                  "99999999999999999999", "0x10", "3.0", " 3"])


@st.composite
def train_cases(draw):
    parts = {"gait": "tripod", "architecture": "proposed", "robot": "phantomx", "network": "paper", "training": "paper"}
    data = {}
    for part in draw(st.lists(st.sampled_from(list(parts)), unique=True, max_size=3)):
        choice = draw(st.sampled_from(["name", "inline", "hostile"]))
        if choice == "name":
            data[part] = draw(st.sampled_from(shipped(part) + ["nosuch", "../x", "train"]))
        elif choice == "inline":
            base = load(part, parts[part]).model_dump(mode="json")
            data[part] = mutate(base, draw(st.sampled_from(paths(base))), draw(VALUES), draw(st.sampled_from(["replace", "delete", "unknown"])))
        else:
            data[part] = draw(VALUES)
    if draw(st.booleans()):
        data[draw(TEXT)] = draw(VALUES)
    raw = encode(yaml.safe_dump(data, allow_unicode=True), draw(st.just("utf-8") | st.sampled_from(ENCODINGS)))
    options = []
    for option, values in (("--duration", OPTION_NUMBERS), ("--seed", OPTION_NUMBERS),
                           ("--log", st.sampled_from(["full", "summary", "most", ""])),
                           ("--gait", st.sampled_from(["ripple", "nosuch", "", "tripod.yaml"]))):
        if draw(st.booleans()):
            options += [option, draw(values)]
    return raw, options


@SETTINGS
@given(case=train_cases())
def test_train_options_and_run_files_run_or_are_one_line(folder, case, monkeypatch):
    """``cpgctl train --config RUN.yaml [options]``: validated (the training itself stubbed) or one line."""
    import cpgctl.engine.train

    monkeypatch.setattr(cpgctl.engine.train, "train", stop)
    raw, options = case
    path = folder / "run.yaml"
    path.write_bytes(raw)
    out = folder / "train-out"
    code, err = cli(["train", "--config", str(path), "--out", str(out), *options])
    assert_ran_or_one_line(code, err, str(path), "--", "gait", "config")
    assert path.read_bytes() == raw and not out.exists()


# --------------------------------------------------------------------------- sweep files and sweep run options
AXES = ["architecture", "gait", "network.matsuoka.lambda1", "network.matsuoka.lambda2", "scenario.delta",
        "scenario.duration", "scenario.name", "scenario.kind", "robot.theta2", "training.duration", "training.seed",
        "seed", "network.", "", "x.y", "robot.kappa.coxa", "network.adaptation"]


@pytest.fixture(scope="module")
def scenario_files(folder) -> list[str]:
    """Scenario files whose names collide with reserved logs, the sweep's own files, or a shipped scenario."""
    files = []
    for i, name in enumerate(["train", "reference.old", "results", "sweep-times", "phase-shift", "Train", "ok-name"]):
        path = folder / f"scenario{i}.yaml"
        path.write_text(yaml.safe_dump({"name": name, "kind": "phase-shift", "duration": 3.0, "t_shift": 1.0}))
        files.append(str(path))
    return files


@st.composite
def sweep_cases(draw, scenario_files):
    data = {"training": {"duration": 3}, "scenarios": ["phase-shift"], "axes": {"architecture": ["proposed"]}, "seeds": [0]}
    for _ in range(draw(st.integers(0, 3))):
        what = draw(st.sampled_from(["axis", "scenarios", "seeds", "zip", "top", "name"]))
        if what == "axis":
            plausible = NUMBERS | st.sampled_from(["proposed", "self-sense", "circ-sense", "tripod", "ripple", "paper"])
            data.setdefault("axes", {})[draw(st.sampled_from(AXES))] = draw(
                st.lists(plausible, min_size=1, max_size=3) | st.lists(VALUES, max_size=3) | VALUES)
        elif what == "scenarios":
            data["scenarios"] = draw(st.lists(st.sampled_from(scenario_files + ["phase-shift", "sensory-cut", "nosuch"])
                                              | TEXT, max_size=3) | VALUES)
        elif what == "seeds":
            data["seeds"] = draw(st.sampled_from([1, 3, 0, -1, 10**9, 2**32, [0, 0], [2**32], {"start": 2, "stop": 4},
                                                  {"start": 0, "stop": 2**40}, {"stop": 1, "x": 1}, True]) | VALUES)
        elif what == "zip":
            data["zip"] = draw(st.lists(st.lists(st.sampled_from(AXES), max_size=3), max_size=2) | VALUES)
        elif what == "name":
            data["name"] = draw(TEXT | VALUES)
        else:
            data[draw(st.sampled_from(["gait", "network", "robot", "training", "architecture", "nosuch"]))] = draw(VALUES)
    raw = encode(yaml.safe_dump(data, allow_unicode=True), draw(st.just("utf-8") | st.sampled_from(ENCODINGS)))
    options = []
    for option, values in (("--workers", OPTION_NUMBERS), ("--log", st.sampled_from(["full", "most"])),
                           ("--scheduler", st.sampled_from(["tcp://127.0.0.1:1", "nonsense"]))):
        if draw(st.integers(0, 3)) == 0:
            options += [option, draw(values)]
    return raw, options


@SETTINGS
@given(data=st.data())
def test_sweep_files_and_options_run_or_are_one_line(folder, scenario_files, data, monkeypatch):
    """``cpgctl sweep run SWEEP.yaml --out DIR [options]``: every point validated (the sweep itself stubbed) or
    one line; the folder not made."""
    import cpgctl.studies.sweep

    monkeypatch.setattr(cpgctl.studies.sweep, "run_sweep", stop)
    raw, options = data.draw(sweep_cases(scenario_files))
    path = folder / "sweep.yaml"
    path.write_bytes(raw)
    out = folder / "sweep-out"
    before = snapshot(folder)
    code, err = cli(["sweep", "run", str(path), "--out", str(out), *options])
    assert_ran_or_one_line(code, err, str(path), "--workers", "--log", "--scheduler")
    assert snapshot(folder) == before and not out.exists()


# --------------------------------------------------------------------------- evaluate options on a trained folder
@pytest.fixture(scope="module")
def trained(folder) -> Path:  # its own, not the shared one: the cases name it relative to ``folder`` (--run trained)
    from cpgctl.config import load_run
    from cpgctl.engine.train import train

    run = folder / "trained"
    assert train(load_run(duration=3.0), run, log="summary").status == "complete"
    return run


@SETTINGS
@given(kind=st.sampled_from(["phase-shift", "sensory-cut", "period-change", "slope", "leg-damage"]),
       delta=st.none() | OPTION_NUMBERS, t_shift=st.none() | OPTION_NUMBERS, duration=st.none() | OPTION_NUMBERS,
       scenario=st.none() | st.sampled_from(["phase-shift", "slope", "nosuch", "scenario0.yaml", "../x"]),
       run=st.sampled_from(["trained", "missing", "trained/train.h5"]))
def test_evaluate_options_run_or_are_one_line(folder, trained, scenario_files, monkeypatch, kind, delta, t_shift,
                                              duration, scenario, run):
    """``cpgctl evaluate KIND --run DIR [options]``: validated against the trained run (the scenario itself
    stubbed where the folder's lock would be taken) or one line; the run folder unchanged."""
    import cpgctl.store.runfolder

    monkeypatch.setattr(cpgctl.store.runfolder, "FolderLock", stop)
    args = ["evaluate", kind, "--run", str(folder / run)]
    for option, value in (("--delta", delta), ("--t-shift", t_shift), ("--duration", duration)):
        if value is not None and (option != "--delta" or kind in ("phase-shift", "sensory-cut")) and \
                (option != "--t-shift" or kind in ("phase-shift", "sensory-cut", "period-change")):
            args += [option, value]
    if scenario is not None:
        args += ["--scenario", str(folder / scenario) if scenario.endswith(".yaml") else scenario]
    before = snapshot(trained)
    code, err = cli(args)
    assert_ran_or_one_line(code, err, "--", str(folder), "scenario")
    assert snapshot(trained) == before


# --------------------------------------------------------------------------- what the generated cases found
def test_a_run_file_naming_a_missing_part_names_the_file(folder, monkeypatch):
    import cpgctl.engine.train

    monkeypatch.setattr(cpgctl.engine.train, "train", stop)
    path = folder / "missing-part.yaml"
    path.write_text("training: nosuch\n")
    code, err = cli(["train", "--config", str(path), "--out", str(folder / "x")])
    assert code == 2 and err.startswith(f"error: {path}: training: training 'nosuch': not a file"), err


def test_a_key_with_a_carriage_return_stays_one_line(folder):
    path = folder / "cr.yaml"
    path.write_text(yaml.safe_dump({"robot": {"\r": 1}}))
    code, err = cli(["train", "--config", str(path), "--out", str(folder / "x")])
    assert code == 2 and err == f"error: {path} [robot]: \\r: unknown key\n", repr(err)


def test_a_sweep_of_too_many_points_is_refused_before_it_is_built(folder):
    path = folder / "huge.yaml"
    path.write_text("seeds: {start: 0, stop: 4294967296}\n")
    code, err = cli(["sweep", "run", str(path), "--out", str(folder / "huge")])
    assert code == 2 and err == f"error: {path}: axes and seeds make 4294967296 points, more than 100000 " \
                                "(split the sweep)\n", err
