"""The fit/detect command line, and hostile input at the command line (issue 2)."""

import contextlib
import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from mtshapelets import Dataset, Episode
from mtshapelets.cli import main
from mtshapelets.io import save_db_csv
from toydata import toy_dataset

SMALL = ["--sl-max", "20", "--n-lengths", "2", "--w-ext", "8"]
HEADER = "t;x;y;z;label;time_stamps\n"


@pytest.fixture(scope="module")
def data_csv(tmp_path_factory):
    series, labels, events = toy_dataset(seed=3)
    ds = Dataset([Episode(s, lab, ev) for s, lab, ev in zip(series, labels, events, strict=True)])
    path = tmp_path_factory.mktemp("data") / "toy.csv"
    save_db_csv(ds, path)
    return path


@pytest.fixture(scope="module")
def model_json(data_csv, tmp_path_factory):
    out = tmp_path_factory.mktemp("model") / "model.json"
    assert main(["fit", str(data_csv), "-o", str(out), "-q", *SMALL]) == 0
    return out


def _one_line_error(capsys, rc):
    err = capsys.readouterr().err.strip().splitlines()
    assert rc != 0
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    return err[0]


def test_fit_writes_a_loadable_model(model_json):
    data = json.loads(model_json.read_text())
    assert set(data["classes"]) == {"bump", "dip", "rise"}


def test_detect_prints_and_writes_json(capsys, data_csv, model_json, tmp_path):
    out = tmp_path / "events.json"
    assert main(["detect", str(model_json), str(data_csv), "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    data = json.loads(out.read_text())
    n_events = sum(len(ep["events"]) for ep in data["episodes"])
    assert n_events == len(printed.strip().splitlines()) > 20
    labels = {e["label"] for ep in data["episodes"] for e in ep["events"]}
    assert labels == {"bump", "dip", "rise"}


def _csv(tmp_path, body, name="bad.csv"):
    p = tmp_path / name
    p.write_bytes(body if isinstance(body, bytes) else body.encode())
    return p


CELL = repr([0.0] * 30)
T = repr([i / 25 for i in range(30)])
HOSTILE = {
    "code in a cell": HEADER + f"{T};__import__('os').system('touch PWNED');{CELL};{CELL};[];[]\n",
    "missing column": "t;x;y;label;time_stamps\n" + f"{T};{CELL};{CELL};[];[]\n",
    "ragged lengths": HEADER + f"{T};{[0.0] * 29!r};{CELL};{CELL};[];[]\n",
    "nan": HEADER + f"{T};{CELL.replace('0.0', 'nan', 1)};{CELL};{CELL};[];[]\n",
    "1e999": HEADER + f"{T};{CELL.replace('0.0', '1e999', 1)};{CELL};{CELL};[];[]\n",
    "non-numeric": HEADER + f"{T};{CELL.replace('0.0', 'abc', 1)};{CELL};{CELL};[];[]\n",
    "label mismatch": HEADER + f"{T};{CELL};{CELL};{CELL};['a', 'b'];[[1]]\n",
    "index out of range": HEADER + f"{T};{CELL};{CELL};{CELL};['a'];[[30]]\n",
    "negative index": HEADER + f"{T};{CELL};{CELL};{CELL};['a'];[[-1]]\n",
    "deep brackets": HEADER + f"{T};{CELL};{CELL};{CELL};['a'];" + "[" * 20000 + "]" * 20000 + "\n",
    "empty file": "",
    "header only": HEADER,
    "random bytes": bytes(np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8)),
    "all too short": HEADER
    + "".join(
        f"[0.0, 0.04];[1.0, 2.0];[1.0, 2.0];[1.0, 2.0];{lab};{ts}\n"
        for lab, ts in (("['a']", "[[0]]"), ("[]", "[]"))
    ),
    "no labelled episode": HEADER + f"{T};{CELL};{CELL};{CELL};[];[]\n" * 3,
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_data_gives_one_line_error_and_no_output(capsys, tmp_path, case, monkeypatch):
    monkeypatch.chdir(tmp_path)
    bad = _csv(tmp_path, HOSTILE[case])
    out = tmp_path / "model.json"
    rc = main(["fit", str(bad), "-o", str(out), "-q", *SMALL])
    line = _one_line_error(capsys, rc)
    assert line.startswith("mtshapelets fit: error:")
    assert not out.exists()
    assert not (tmp_path / "PWNED").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["bad.csv"]


def test_missing_data_file(capsys, tmp_path):
    rc = main(["fit", str(tmp_path / "nope.csv"), "-o", str(tmp_path / "m.json")])
    assert "nope.csv" in _one_line_error(capsys, rc)
    assert not (tmp_path / "m.json").exists()


@pytest.mark.parametrize(
    "body",
    [
        "",
        "{",
        '{"format": "mtshapelets-model"',
        "[]",
        '{"format": "mtshapelets-model", "schema_version": 1}',
        "\x00\xff",
    ],
)
def test_malformed_or_truncated_model(capsys, tmp_path, data_csv, body):
    m = tmp_path / "model.json"
    m.write_text(body, encoding="latin-1")
    out = tmp_path / "ev.json"
    rc = main(["detect", str(m), str(data_csv), "--json", str(out)])
    assert "model.json" in _one_line_error(capsys, rc)
    assert not out.exists()


def test_truncated_real_model(capsys, tmp_path, data_csv, model_json):
    m = tmp_path / "cut.json"
    text = model_json.read_text()
    m.write_text(text[: len(text) // 3])
    rc = main(["detect", str(m), str(data_csv)])
    assert "not valid JSON" in _one_line_error(capsys, rc)


def test_missing_model(capsys, tmp_path, data_csv):
    rc = main(["detect", str(tmp_path / "none.json"), str(data_csv)])
    assert "none.json" in _one_line_error(capsys, rc)


def test_output_directory_missing(capsys, tmp_path, data_csv):
    rc = main(["fit", str(data_csv), "-o", str(tmp_path / "no" / "m.json"), "-q", *SMALL])
    assert "does not exist" in _one_line_error(capsys, rc)


def test_bad_parameter_value(capsys, data_csv, tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["fit", str(data_csv), "-o", str(tmp_path / "m.json"), "--sl-max", "-3"])
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_console_script_runs_without_traceback(tmp_path):
    bad = _csv(tmp_path, HOSTILE["code in a cell"])
    proc = subprocess.run(
        [sys.executable, "-m", "mtshapelets", "fit", str(bad), "-o", str(tmp_path / "m.json")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ},
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert not (tmp_path / "PWNED").exists() and not (tmp_path / "m.json").exists()


# -- the first-run compile notice --------------------------------------------


def test_compile_notice_speaks_only_when_numba_compiles():
    import io

    import numba

    from mtshapelets.cli._common import compile_notice

    @numba.njit  # a fresh function, no cache: it must compile
    def _inner(x):
        return x + 1.0

    @numba.njit
    def _outer(a):
        s = 0.0
        for v in a:
            s += _inner(v)
        return s

    out = io.StringIO()
    with compile_notice(out) as tally:
        assert _outer(np.ones(3)) == 6.0
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("compiling the numba kernels")
    assert tally["kernels"] == 1  # _inner compiles inside _outer: one top-level kernel
    assert lines[1] == f"compiled 1 kernel in {tally['seconds']:.1f} s" and len(lines) == 2
    again = io.StringIO()
    with compile_notice(again) as tally2:
        _outer(np.ones(4))  # compiled already: nothing to say
    assert again.getvalue() == "" and tally2 == {"kernels": 0, "seconds": 0.0}


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_cli_tells_an_interactive_user_about_compiling(monkeypatch, data_csv, tmp_path):
    import mtshapelets.cli._common as common

    calls = []

    @contextlib.contextmanager
    def fake_notice(stream=None):
        calls.append(stream)
        yield {"kernels": 0, "seconds": 0.0}

    monkeypatch.setattr(common, "compile_notice", fake_notice)
    model = tmp_path / "m.json"
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # a pipe or a log: no notice
    assert main(["fit", str(data_csv), "-o", str(model), *SMALL]) == 0
    assert calls == []
    monkeypatch.setattr(sys, "stderr", _Tty())
    assert main(["fit", str(data_csv), "-o", str(model), "-q", *SMALL]) == 0
    assert calls == []  # -q: quiet
    assert main(["fit", str(data_csv), "-o", str(model), *SMALL]) == 0
    assert calls == [None]


def test_detect_into_a_closed_pipe_stops_quietly(data_csv, model_json):
    # `mtshapelets detect ... | head -1`: the reader goes away before the output ends
    cmd = [sys.executable, "-m", "mtshapelets.cli.main", "detect", str(model_json), str(data_csv)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    first = proc.stdout.readline()
    proc.stdout.close()  # like head after its line
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert first.strip() and "Traceback" not in err and "BrokenPipe" not in err, err
