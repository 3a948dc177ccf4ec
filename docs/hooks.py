"""mkdocs hook (mkdocs.yml ``hooks:``): the pages that are made from the code at build time, so that they
cannot go stale.

- ``reference/config.md``: every field of every config model (``cpgctl.config``, and the sweep file), from
  the pydantic models themselves: type, default, allowed values (the validators' bounds and messages) and
  description (the field's docstring).
- ``reference/shipped-configs.md``: every YAML of ``configs/`` with the comment at its top.
- ``reference/cli.md``: every command and option of ``cpgctl``, from the Typer app through click's
  introspection, as ``--help`` shows them.
- ``studies/``: every ``research/<study>/README.md`` present at build time (with the other files of its
  folder, so its images and links resolve), an index page, and the nav section "Studies" filled with them.
"""

from __future__ import annotations

import ast
import inspect
import json
import re
import textwrap
import types
import typing
from pathlib import Path, PurePosixPath

import annotated_types
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic.functional_validators import AfterValidator, BeforeValidator
from pydantic_core import PydanticUndefined

STUDIES = "Studies"
"""The nav section the studies go under (mkdocs.yml holds it with the index only)."""


# --------------------------------------------------------------------------- text helpers
def _oneline(text: str | None) -> str:
    """A docstring as one Markdown table cell: RST ``code`` as Markdown code, no newlines, no bare pipes."""
    if not text:
        return ""
    text = " ".join(inspect.cleandoc(text).split())
    text = text.replace("``", "`")
    parts = text.split("`")
    for i in range(0, len(parts), 2):  # outside code spans: keep _ and * literal (eq. subscripts, products)
        parts[i] = re.sub(r"([_*\[\]])", r"\\\1", parts[i]).replace("<", "&lt;")
    return "`".join(parts).replace("|", "\\|")


def _code(text: str) -> str:
    return "`" + text.replace("|", "\\|").replace("`", "'") + "`"


def _raises(func) -> list[str]:
    """The messages of a validator's ``raise ValueError(...)``, as the user reads them (an f-string's
    placeholders as …, a trailing ", got …" dropped); none if its source is not at hand."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    except (OSError, TypeError, SyntaxError):
        return []
    messages = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call) and node.exc.args:
            arg = node.exc.args[0]
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                text = arg.value
            elif isinstance(arg, ast.JoinedStr):
                text = "".join(v.value if isinstance(v, ast.Constant) else "…" for v in arg.values)
            else:
                continue
            messages.append(re.sub(r",? got .*$", "", text).replace("{{", "{").replace("}}", "}"))
    return messages


def _checks(func) -> list[str]:
    """What a validator checks: its error messages, else the first sentence of its docstring."""
    return _raises(func) or [d for d in [_plain(func.__doc__).split(". ")[0]] if d]


def _plain(text: str | None) -> str:
    return " ".join(inspect.cleandoc(text).split()) if text else ""


# --------------------------------------------------------------------------- config reference
def _attribute_docs(cls: type) -> dict[str, str]:
    """The docstring under each annotated field of a class body (PEP 257 attribute docstrings)."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError):
        return {}
    body = tree.body[0].body
    docs = {}
    for node, after in zip(body, body[1:]):
        if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(after, ast.Expr)
                and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str)):
            docs[node.target.id] = after.value.value
    return docs


def _number(x) -> str:
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def _value(v) -> str:
    """A default as YAML would write it, compactly."""
    if isinstance(v, BaseModel):
        v = v.model_dump()
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_value(k)}: {_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(map(_value, v)) + "]"
    if v is None or isinstance(v, bool):
        return json.dumps(v)
    return _number(v) if isinstance(v, (int, float)) else str(v)


def _rule(item) -> str | None:
    """What one piece of a field's metadata allows, in words."""
    for kind, attr, sign in ((annotated_types.Ge, "ge", "≥"), (annotated_types.Gt, "gt", ">"),
                             (annotated_types.Le, "le", "≤"), (annotated_types.Lt, "lt", "<")):
        if isinstance(item, kind):
            return f"{sign} {_number(getattr(item, attr))}"
    if isinstance(item, annotated_types.MinLen):
        return f"at least {item.min_length} items"
    if isinstance(item, annotated_types.MaxLen):
        return f"at most {item.max_length} items"
    if isinstance(item, FieldInfo):
        return "; ".join(r for r in map(_rule, item.metadata) if r) or None
    if isinstance(item, (AfterValidator, BeforeValidator)):
        bounds = inspect.getclosurevars(item.func).nonlocals
        if {"lo", "hi"} <= set(bounds):  # cpgctl.config.between(lo, hi, above=...)
            low = "<" if bounds.get("above") else "≤"
            return f"{_number(bounds['lo'])} {low} x ≤ {_number(bounds['hi'])}"
        if isinstance(item, AfterValidator):  # a BeforeValidator converts (JSON keys), it does not restrict
            return "; ".join(_checks(item.func)) or None
    return None


def _split(annotation):
    """(type without Annotated, its metadata)."""
    if typing.get_origin(annotation) is typing.Annotated:
        base, *meta = typing.get_args(annotation)
        inner, more = _split(base)
        return inner, [*more, *meta]
    return annotation, []


def _type(annotation, models: dict[type, str]) -> tuple[str, list[str]]:
    """(the type in words, the rules its parts carry) of an annotation; a model links to its section."""
    annotation, meta = _split(annotation)
    rules = [r for r in map(_rule, meta) if r]
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Literal:
        return "one of " + ", ".join(_code(json.dumps(a)) for a in args), rules
    if origin in (typing.Union, types.UnionType):
        words = []
        for a in args:
            if a is type(None):
                continue
            word, more = _type(a, models)
            words.append(word)
            rules += more
        return " or ".join(words) + (" or null" if type(None) in args else ""), rules
    if origin in (list, tuple, set):
        word, more = _type(args[0], models) if args else ("any", [])
        return f"list of {word}", rules + [f"each {r}" for r in more]
    if origin is dict:
        key, kr = _type(args[0], models)
        value, vr = _type(args[1], models)
        return f"mapping {key} → {value}", rules + [f"key {r}" for r in kr] + [f"value {r}" for r in vr]
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return f"[{annotation.__name__}](#{models.get(annotation, annotation.__name__.lower())})", rules
    if annotation is typing.Any:
        return "any", rules
    return getattr(annotation, "__name__", str(annotation)), rules


def _default(field: FieldInfo) -> str:
    if field.is_required():
        return "required"
    value = field.default_factory() if field.default_factory is not None else field.default
    if value is PydanticUndefined:
        return "required"
    if isinstance(value, BaseModel) and all(not f.is_required() for f in type(value).model_fields.values()) \
            and value == type(value)():
        return f"[its defaults](#{type(value).__name__.lower()})"
    return _code(_value(value))


def _field_validators(model: type[BaseModel]) -> dict[str, list[str]]:
    rules: dict[str, list[str]] = {}
    for dec in model.__pydantic_decorators__.field_validators.values():
        for name in dec.info.fields:
            rules.setdefault(name, []).extend(_checks(dec.func))
    return rules


def _nested(annotation) -> list[type[BaseModel]]:
    """The models an annotation holds (through unions, lists, mappings)."""
    annotation, _ = _split(annotation)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for a in typing.get_args(annotation) for m in _nested(a)]


def config_models() -> list[tuple[str, type[BaseModel], str]]:
    """(title, model, where a user writes it) of every config model, the YAML kinds first, each nested model
    after the first model that holds it, then any model ``cpgctl.config`` exports that none holds."""
    import cpgctl.config as config
    from cpgctl.studies.sweep import SweepFile

    parts = config.KINDS["run"].model_fields
    roots = [(kind, model, f"a YAML file of `configs/{kind}/`" + (f", or the `{kind}:` part of a run file"
                                                                   if kind in parts else ""))
             for kind, model in config.KINDS.items() if kind != "run"]
    roots.append(("run", config.KINDS["run"], "a run file (`cpgctl train --config`); its parts as above"))
    roots.append(("sweep", SweepFile, "a sweep file (`cpgctl sweep run`, `configs/sweep/`)"))
    order: list[tuple[str, type[BaseModel], str]] = []
    seen: set[type] = set()

    def visit(title, model, where):
        if model in seen:
            return
        seen.add(model)
        order.append((title, model, where))
        for name, field in model.model_fields.items():
            for inner in _nested(field.annotation):
                visit(name, inner, f"`{name}:` inside {model.__name__}")

    for root in roots:
        visit(*root)
    for name in config.__all__:
        obj = getattr(config, name)
        if isinstance(obj, type) and issubclass(obj, BaseModel):
            visit(name, obj, "exported by `cpgctl.config`")
    return order


def config_reference() -> str:
    models = config_models()
    anchors = {model: model.__name__.lower() for _, model, _ in models}
    out = ["# Configuration reference", "",
           "Every field of every config model, generated from the pydantic models when the site is built "
           "(`docs/hooks.py`), so it says what the code accepts. Every model rejects unknown keys; numbers are "
           "finite, booleans are not numbers, a whole-number field refuses `1.5`. A value outside what is allowed "
           "is one line naming the file and the field, exit status 2 ([guarantees](guarantees.md)). How the parts "
           "fit together: [Configs](../guide/configs.md).", ""]
    for title, model, where in models:
        out += [f"## {model.__name__} {{#{anchors[model]}}}", "", f"*{where}*", ""]
        if model.__doc__ and model.__doc__ is not BaseModel.__doc__:
            out += [_oneline(model.__doc__), ""]
        docs, checks = _attribute_docs(model), _field_validators(model)
        out += ["| field | type | default | allowed | description |", "|---|---|---|---|---|"]
        for name, field in model.model_fields.items():
            word, rules = _type(field.annotation, anchors)
            rules += [_rule(m) for m in field.metadata if _rule(m)]
            rules += checks.get(name, [])
            text = field.description or docs.get(name, "")
            out.append(f"| `{name}` | {word} | {_default(field)} | {'; '.join(_oneline(r) for r in rules)} "
                       f"| {_oneline(text)} |")
        joint = [c for d in model.__pydantic_decorators__.model_validators.values() if d.info.mode != "wrap"
                 for c in _checks(d.func)]
        if joint:
            out += ["", "Checked across fields:", ""] + [f"- {_oneline(j)}" for j in joint]
        out.append("")
    return "\n".join(out)


def _leading_comment(path: Path) -> str:
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    return " ".join(lines)


def shipped_configs(root: Path) -> str:
    """Every YAML of the shipped configs folder, by kind, with the comment at its top."""
    out = ["# Shipped configs", "",
           "Every config that ships with cpgctl (the repository's `configs/`, installed as the package "
           "`cpgctl.configs`), listed from the folder when the site is built (`docs/hooks.py`), each with the "
           "comment at its top. An option that takes a gait, an architecture, a scenario, a robot, a modulation, a network or a "
           "training takes the name (the file name without `.yaml`) or a path to a YAML file of your own. The "
           "fields: [Configuration reference](config.md).", ""]
    for folder in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(("_", "."))):
        out += [f"## {folder.name}", "", "| name | what |", "|---|---|"]
        for path in sorted(folder.glob("*.yaml")):
            out.append(f"| `{path.stem}` | {_oneline(_leading_comment(path))} |")
        out.append("")
    return "\n".join(out)


# --------------------------------------------------------------------------- CLI reference
def _commands(command, ctx, path):
    yield path, command, ctx
    for name, sub in getattr(command, "commands", {}).items():
        if not sub.hidden:
            yield from _commands(sub, command.context_class(sub, info_name=name, parent=ctx), [*path, name])


def cli_reference() -> str:
    import typer

    from cpgctl.cli.app import app

    root = typer.main.get_command(app)
    out = ["# Command-line reference", "",
           "Every command and option of `cpgctl`, generated from the command-line app when the site is built "
           "(`docs/hooks.py`): the same text as `cpgctl ... --help`. How to use them: "
           "[Commands](../guide/commands.md).", ""]
    for path, command, ctx in _commands(root, root.context_class(root, info_name="cpgctl"), ["cpgctl"]):
        level = "#" * min(len(path) + 1, 4)
        out += [f"{level} {' '.join(path)}", "", "```text", command.get_usage(ctx).replace("Usage: ", ""), "```", ""]
        if command.help:
            out += [_oneline(par) + "\n" for par in inspect.cleandoc(command.help).split("\n\n")]
        records = [(p, p.get_help_record(ctx)) for p in command.params if not getattr(p, "hidden", False)]
        for kind in ("argument", "option"):
            rows = [r for p, r in records if r and p.param_type_name == kind]
            if rows:
                out += [f"| {kind} | |", "|---|---|"] + [f"| {_code(r[0])} | {_oneline(r[1])} |" for r in rows] + [""]
        subs = [n for n, s in getattr(command, "commands", {}).items() if not s.hidden]
        if subs:
            out += ["Sub-commands: " + ", ".join(f"`{n}`" for n in subs), ""]
    return "\n".join(out)


# --------------------------------------------------------------------------- studies
def _title(readme: Path) -> str:
    for line in readme.read_text(encoding="utf-8").splitlines():
        if line.startswith("# "):
            return line[2:].strip()
    return readme.parent.name


def _summary(readme: Path) -> str:
    """The first paragraph after the title."""
    lines, paragraph = readme.read_text(encoding="utf-8").splitlines(), []
    for line in lines:
        if line.startswith("#") or (not line.strip() and not paragraph):
            continue
        if not line.strip() or line.startswith(("|", "```", "- ", "* ")):
            break
        paragraph.append(line.strip())
    return re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", " ".join(paragraph))  # its links are the study folder's


def studies(research: Path) -> list[Path]:
    """Every research/<study>/README.md, by study name."""
    return sorted(research.glob("*/README.md")) if research.is_dir() else []


def studies_index(readmes: list[Path]) -> str:
    out = ["# Studies", "",
           "Each study of cpgctl beyond the product lives in its own folder `research/<study>/` of the repository: "
           "its driver, its sweep file, its result table, its notes (the page shown here) and a smoke test that "
           "CI runs at reduced size. The pages are the folders' `README.md` as they are at build time.", ""]
    if not readmes:
        out += ["No study is in this checkout (no `research/*/README.md`).", ""]
    for readme in readmes:
        out += [f"- [{_title(readme)}]({readme.parent.name}/README.md): {_summary(readme)}".rstrip(": "), ""]
    return "\n".join(out)


_LINK = re.compile(r"(!?\[[^\]]*\]\()([^)\s]+)(\))")


def rewrite_links(markdown: str, source: Path, repo: Path, docs: Path, page_uri: str) -> str:
    """A study page's relative links as the site sees them: to its own folder and to other studies as they
    are (copied alongside), to docs/ pages as site paths, to any other file of the repository as its path in
    code (the site does not hold it)."""
    page_dir = PurePosixPath(page_uri).parent
    research = repo / "research"

    def fix(match):
        target = match.group(2)
        if re.match(r"^[a-z][a-z0-9+.-]*:|^#|^/", target):
            return match.group(0)
        path, _, anchor = target.partition("#")
        resolved = (source.parent / path).resolve()
        for folder, site in ((research, "studies"), (docs, "")):
            try:
                rel = resolved.relative_to(folder.resolve())
            except ValueError:
                continue
            if folder is research and not (research / rel.parts[0] / "README.md").is_file():
                break
            to = PurePosixPath(site, *rel.parts) if site else PurePosixPath(*rel.parts)
            up = "../" * len(page_dir.parts)
            return match.group(1) + up + str(to) + (f"#{anchor}" if anchor else "") + match.group(3)
        try:
            shown = resolved.relative_to(repo.resolve())
        except ValueError:
            shown = PurePosixPath(path)
        text = match.group(1)[:-2].lstrip("!").strip("[]")
        return f"{text} (`{shown}`)" if text and text.strip("`") != str(shown) else f"`{shown}`"

    out, fenced = [], False
    for line in markdown.splitlines(keepends=True):
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
        out.append(line if fenced else _LINK.sub(fix, line))
    return "".join(out)


# --------------------------------------------------------------------------- mkdocs events
_SOURCES: dict[str, Path] = {}
"""The study pages of this build: site path -> the research/<study>/README.md it is."""


def on_files(files, config):
    from mkdocs.structure.files import File, InclusionLevel

    repo = Path(config["config_file_path"]).parent
    files.append(File.generated(config, "reference/config.md", content=config_reference()))
    files.append(File.generated(config, "reference/cli.md", content=cli_reference()))
    files.append(File.generated(config, "reference/shipped-configs.md", content=shipped_configs(repo / "configs")))
    readmes = studies(repo / "research")
    files.append(File.generated(config, "studies/index.md", content=studies_index(readmes)))
    for readme in readmes:
        for path in sorted(readme.parent.rglob("*")):
            rel = path.relative_to(readme.parent)
            if path.is_file() and not any(p.startswith((".", "__")) for p in rel.parts):
                uri = f"studies/{readme.parent.name}/{rel.as_posix()}"
                file = File.generated(config, uri, abs_src_path=str(path))
                if path.suffix == ".md" and path != readme:
                    file.inclusion = InclusionLevel.NOT_IN_NAV
                files.append(file)
    pages = ["studies/index.md"] + [f"studies/{r.parent.name}/README.md" for r in readmes]
    for entry in config["nav"] or []:
        if isinstance(entry, dict) and STUDIES in entry:
            entry[STUDIES] = pages
    _SOURCES.clear()
    _SOURCES.update({f"studies/{r.parent.name}/README.md": r for r in readmes})
    return files


def on_page_markdown(markdown, page, config, files):
    source = _SOURCES.get(page.file.src_uri)
    if source is None:
        return markdown
    repo = Path(config["config_file_path"]).parent
    return rewrite_links(markdown, source, repo, Path(config["docs_dir"]), page.file.src_uri)
