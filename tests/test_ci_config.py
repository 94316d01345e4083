"""CI checks itself: the passes of ``make test`` and the ruff limits cannot silently go."""

import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
KERNELS = "src/mtshapelets/_kernels/**"
LIMITS = {"C901", "PLR0913"}

#: The only lines that may silence a limit: the estimator's ``__init__``
#: (scikit-learn wants every hyperparameter as its own keyword), the
#: simulator's numba kernel outside ``_kernels`` and its Python twin.
NOQA_ALLOWED = {
    ("src/mtshapelets/detector.py", "def __init__("),
    # the keyword options of one evaluation (split, runner, groups, stamped share)
    ("src/mtshapelets/evaluation/crossval.py", "def cross_validate("),
    ("src/mtshapelets/evaluation/curves.py", "def label_curve("),
    ("src/mtshapelets/simulation/physics.py", "def integrate("),
    ("tests/test_simulation.py", "def integrate_naive("),
}


@pytest.fixture(scope="module")
def ruff_lint():
    with (ROOT / "pyproject.toml").open("rb") as fh:
        return tomllib.load(fh)["tool"]["ruff"]["lint"]


def _make_variables(text):
    return dict(re.findall(r"^([A-Z_]+)\s*:?=\s*(.*?)\s*$", text, flags=re.M))


def _recipe(target):
    """The command lines of a Makefile target, with ``$(VAR)`` of the Makefile expanded."""
    text = (ROOT / "Makefile").read_text(encoding="utf-8")
    match = re.search(rf"^{target}:[^\n]*\n((?:\t[^\n]*\n?)+)", text, flags=re.M)
    assert match, f"Makefile has no {target!r} target with commands"
    variables = _make_variables(text)
    lines = []
    for line in match.group(1).splitlines():
        for _ in range(5):  # nested variables
            line = re.sub(r"\$\((\w+)\)", lambda m: variables.get(m.group(1), m.group(0)), line)
        lines.append(line.strip())
    return lines


def test_ruff_enforces_complexity_and_argument_limits(ruff_lint):
    assert {"C901", "PLR0913"} <= set(ruff_lint["select"])
    assert not {"C901", "PLR0913"} & set(ruff_lint.get("ignore", []))
    assert ruff_lint["mccabe"]["max-complexity"] == 15
    assert ruff_lint["pylint"]["max-args"] == 8


def test_only_the_numba_kernels_are_exempt_from_the_limits(ruff_lint):
    ignores = ruff_lint.get("per-file-ignores", {})
    assert set(ignores.get(KERNELS, [])) >= LIMITS
    for pattern, codes in ignores.items():
        if pattern != KERNELS:
            assert not LIMITS & set(codes), pattern


def test_limits_are_silenced_only_where_allowed():
    found = set()
    for folder in ("src", "tests", "benchmarks", "scripts"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            if rel.startswith("src/mtshapelets/_kernels/"):
                continue
            for line in path.read_text(encoding="utf-8").splitlines():
                m = re.search(r"#\s*noqa:([^#]*)", line)
                if m and LIMITS & set(re.findall(r"[A-Z]+[0-9]+", m.group(1))):
                    found.add((rel, line.split("(")[0].strip() + "("))
    assert found == NOQA_ALLOWED


def test_ci_entry_point_runs_make_test():
    script = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert re.search(r"^make test$", script, flags=re.M)


def _pytest_args(line):
    """The arguments after ``pytest`` (``python -m pytest ...``)."""
    args = line.split()
    return args[args.index("pytest") + 1 :]


def test_make_test_runs_ruff_first_over_all_code():
    lines = _recipe("test")
    assert lines[0].split()[-5:] == ["check", "src", "tests", "benchmarks", "scripts"]
    assert lines[0].split()[0].endswith("ruff")


def test_make_test_runs_the_doctests_of_src():
    lines = _recipe("test")
    suite = [ln for ln in lines if "pytest" in ln and "NUMBA_DISABLE_JIT" not in ln]
    assert len(suite) == 1
    args = _pytest_args(suite[0])
    assert "--doctest-modules" in args and "src" in args and "tests" in args
    assert "-m" not in args and "-k" not in args  # the whole suite, nothing deselected


def test_make_test_runs_the_twin_tests_without_jit():
    lines = _recipe("test")
    nojit = [ln for ln in lines if ln.startswith("NUMBA_DISABLE_JIT=1 ") and "pytest" in ln]
    assert len(nojit) == 1
    args = _pytest_args(nojit[0])
    assert args[args.index("-m") + 1] == "twin"


def test_the_twin_marker_is_registered_and_used():
    with (ROOT / "pyproject.toml").open("rb") as fh:
        markers = tomllib.load(fh)["tool"]["pytest"]["ini_options"]["markers"]
    assert any(m.startswith("twin:") for m in markers)
    # every module that compares kernels with their twins keeps its marked tests
    for name in ("distance", "candidates", "threshold", "streaming"):
        text = (ROOT / "tests" / f"test_{name}.py").read_text(encoding="utf-8")
        assert text.count("@pytest.mark.twin") >= 3, name


def test_tests_import_the_project_directly():
    for path in sorted((ROOT / "tests").glob("*.py")):
        text = path.read_text(encoding="utf-8")
        assert not re.search(r"importorskip\(\s*[\"']mtshapelets", text), path.name


def test_skipped_doctests_say_why():
    for path in sorted((ROOT / "src").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for match in re.finditer(r"doctest: \+SKIP", text):
            before = text[max(0, match.start() - 600) : match.start()]
            assert "Not run here" in before, f"{path.relative_to(ROOT)}: +SKIP without a reason"
