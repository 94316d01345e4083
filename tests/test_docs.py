"""The documentation checks itself: README examples, links, and the model-format tables."""

import json
import re
import shlex
from pathlib import Path

import pytest

import mtshapelets as mts
from mtshapelets._params import PARAMS
from mtshapelets.cli.main import SUBCOMMANDS, build_parser
from toydata import toy_dataset

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
FORMATS = ROOT / "docs" / "formats.md"


def _doc_files():
    docs = sorted((ROOT / "docs").rglob("*.md"))
    return [README, ROOT / "CHANGELOG.md", ROOT / "benchmarks" / "README.md", *docs]


def _code_blocks(text, lang):
    return re.findall(rf"^```{lang}\n(.*?)^```", text, flags=re.S | re.M)


def _cli_examples():
    """Every ``mtshapelets ...`` line of the README's console blocks, as argv lists."""
    out = []
    for block in _code_blocks(README.read_text(encoding="utf-8"), "console"):
        for line in block.splitlines():
            line = line.split(" #", 1)[0].strip()
            if line.startswith("mtshapelets "):
                # shell redirections and pipes are not arguments of the command
                line = re.split(r"\s[<>|]", line, maxsplit=1)[0]
                out.append(shlex.split(line)[1:])
    return out


def test_readme_has_an_example_of_every_subcommand():
    shown = {argv[0] for argv in _cli_examples() if argv}
    missing = sorted(set(SUBCOMMANDS) - shown)
    assert not missing, f"README.md has no `mtshapelets <cmd>` example for {missing}"
    text = README.read_text(encoding="utf-8")
    for name in SUBCOMMANDS:
        assert re.search(rf"^### {name}$", text, flags=re.M), f"README.md lacks a '### {name}'"


@pytest.mark.parametrize("argv", _cli_examples(), ids=lambda a: " ".join(a[:2]))
def test_readme_examples_parse(argv):
    # the options shown in the README exist and take the values shown
    args = build_parser().parse_args(argv)
    assert args.command == argv[0]


def test_readme_make_targets_exist():
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    text = README.read_text(encoding="utf-8")
    for target in [*re.findall(r"`make ([a-z-]+)`", text), "demo", "test"]:
        assert re.search(rf"^{target}:", makefile, flags=re.M), f"no make target {target}"
    assert text.index("make demo") < text.index("## Python")
    assert text.index("make test") < text.index("## Python")


def test_readme_python_example_uses_public_names():
    blocks = _code_blocks(README.read_text(encoding="utf-8"), "python")
    assert blocks
    for block in blocks:
        compile(block, "README.md", "exec")
        for name in re.findall(r"\bmts\.(\w+)", block):
            assert name in mts.__all__, f"README uses mts.{name}, which is not public"
    methods = re.findall(r"\bdet\.(\w+)\(", "\n".join(blocks))
    assert methods
    for name in methods:
        assert callable(getattr(mts.ShapeletEventDetector, name, None)), name


# ----------------------------------------------------------------- links and paths
_OUTSIDE = [
    (re.compile(r"/work\b"), "/work"),
    (re.compile(r"\bSPEC\b"), "SPEC"),
    (re.compile(r"\bshared/"), "shared/"),
]


@pytest.mark.parametrize("path", _doc_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_docs_do_not_point_outside_the_repository(path):
    text = path.read_text(encoding="utf-8")
    for pattern, what in _OUTSIDE:
        m = pattern.search(text)
        where = "" if m is None else text[max(0, m.start() - 40) : m.end() + 40]
        assert m is None, f"{path.name} mentions {what!r}: ...{where}..."
    for m in re.finditer(r"(?<![\w.])((?:\.\./)+)[\w.-]*", text):
        target = (path.parent / m.group(0)).resolve()
        assert target.is_relative_to(ROOT), f"{path.name}: {m.group(0)!r} leaves the repository"


def _slug(heading):
    """GitHub's anchor of a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(path):
    text = path.read_text(encoding="utf-8")
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return {_slug(h) for h in re.findall(r"^#+ (.+)$", text, flags=re.M)}


@pytest.mark.parametrize("path", _doc_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(path):
    text = path.read_text(encoding="utf-8")
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+:", target):
            continue  # http:, https:, mailto:
        file_part, _, anchor = target.partition("#")
        dest = (path.parent / file_part).resolve() if file_part else path
        assert dest.is_relative_to(ROOT), f"{path.name}: link {target} leaves the repository"
        assert dest.exists(), f"{path.name}: link {target} points to a missing file"
        if anchor and dest.suffix == ".md":
            assert anchor in _anchors(dest), f"{path.name}: link {target}: no such heading"


def test_decision_index_lists_every_record():
    folder = ROOT / "docs" / "decisions"
    index = (folder / "README.md").read_text(encoding="utf-8")
    linked = set(re.findall(r"\]\(([\w.-]+\.md)\)", index))
    records = {p.name for p in folder.glob("*.md")} - {"README.md"}
    assert records - linked == set(), "records missing from docs/decisions/README.md"
    assert not (ROOT / "docs" / "decisions.md").exists()


@pytest.mark.parametrize(
    "path",
    sorted(p for p in (ROOT / "docs" / "decisions").glob("*.md") if p.name != "README.md"),
    ids=lambda p: p.name,
)
def test_decision_records_have_the_four_sections(path):
    headings = re.findall(r"^## (\w+)", path.read_text(encoding="utf-8"), flags=re.M)
    assert headings[:4] == ["Context", "Options", "Measurement", "Choice"], path.name


# ------------------------------------------------------------ model JSON schema
def _documented_keys(marker):
    """First-column keys of the table after ``<!-- model-keys: marker -->`` in formats.md."""
    text = FORMATS.read_text(encoding="utf-8")
    m = re.search(rf"<!-- model-keys: {marker} -->\n(.*?)(?:\n\n|\Z)", text, flags=re.S)
    assert m, f"formats.md has no table marked model-keys: {marker}"
    rows = [r for r in m.group(1).splitlines() if r.startswith("| `")]
    return {re.match(r"\| `([^`]+)`", r).group(1): r for r in rows}


@pytest.fixture(scope="module")
def model_dict(tmp_path_factory):
    series, labels, _ = toy_dataset(seed=3, n=24)
    # the count selection and the cap (on by default) write their keys too
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=8, selection="count")
    det.fit(series, labels, rate=25.0, dim_names=("x", "y", "z"))
    path = tmp_path_factory.mktemp("model") / "model.json"
    det.save(path)  # the file users get
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def stamped_provenance():
    """Provenance of a shapelet learned with supervision="timestamps" (its own keys)."""
    series, labels, events = toy_dataset(seed=3, n=24)
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=8, supervision="timestamps")
    det.fit(series, labels, events=events)
    return next(iter(det.to_dict()["classes"].values()))["provenance"]


@pytest.fixture(scope="module")
def nearest_provenance():
    """Provenance of a shapelet learned with selection="nearest" (its own keys)."""
    series, labels, _ = toy_dataset(seed=3, n=24)
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=8, selection="nearest")
    det.fit(series, labels)
    return next(iter(det.to_dict()["classes"].values()))["provenance"]


def test_formats_documents_every_model_key(model_dict, stamped_provenance, nearest_provenance):
    c = next(iter(model_dict["classes"].values()))
    parts = {
        "top": {**model_dict, "tuning": None},  # tuning: written only by a fit with tune
        # every parameter of the table; some are written only when not the default
        "params": {p.key: None for p in PARAMS},
        "training": model_dict["training"],
        # more: only for a class with several shapelets; its provenance keys with it
        "class": {**c, "more": None},
        "provenance": {
            **c["provenance"],
            **stamped_provenance,
            **nearest_provenance,
            **dict.fromkeys(("disjunct", "covers", "delta_ig")),
        },
    }
    for marker, obj in parts.items():
        assert set(_documented_keys(marker)) == set(obj), f"formats.md, model-keys: {marker}"


def test_formats_states_the_schema_version_and_param_defaults(model_dict):
    text = FORMATS.read_text(encoding="utf-8")
    version = model_dict["schema_version"]
    assert re.search(rf"^\| {version} \| {re.escape(mts.__version__)} \|", text, flags=re.M)
    assert f"`{version}`" in _documented_keys("top")["schema_version"]
    assert f'`"{model_dict["format"]}"`' in _documented_keys("top")["format"]
    defaults = mts.ShapeletEventDetector().get_params()
    for key, row in _documented_keys("params").items():
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[2] == f"`{json.dumps(defaults[key])}`", f"default of {key} in formats.md"
