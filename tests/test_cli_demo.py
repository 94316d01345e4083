"""``mtshapelets demo``: simulate, cross-validate, print Table I, write the report."""

import base64
import re
import shutil
import subprocess

import pytest

import mtshapelets.simulation as simulation
from mtshapelets.cli import cmd_demo
from mtshapelets.cli.main import main

SMALL = {"sl_max": 20, "n_lengths": 2, "w_ext": 5, "d_max": 0.5, "sigma_min": 0.325}
MIX = {"free": 2, "plain": 3, "movable_box": 3}


@pytest.fixture
def small_demo(monkeypatch):
    """The demo's code path on a small simulated set with small learning parameters."""
    real = simulation.simulate_wiping
    calls = []

    def simulate(n_episodes=460, seed=0, **kw):
        calls.append((n_episodes, seed))
        return real(n_episodes=n_episodes, seed=seed, mix=MIX, **kw)

    monkeypatch.setattr(simulation, "simulate_wiping", simulate)
    monkeypatch.setattr(cmd_demo, "TABLE1_PARAMS", SMALL)
    import mtshapelets.evaluation.table2 as table2

    monkeypatch.setattr(table2, "TABLE2_PARAMS", {**SMALL, "sigma_min": 0.4})
    monkeypatch.setitem(cmd_demo.TABLE2_CHOICES, "quick", ((0.5,), ("cluster", "both"), False))
    return calls


def test_demo_prints_table1_and_writes_a_self_contained_report(small_demo, tmp_path, capsys):
    out = tmp_path / "demo-output"
    rc = main(["demo", "--out", str(out), "--episodes", "24", "--folds", "2"])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert small_demo == [(24, 0)]
    lines = captured.out.splitlines()
    assert lines[0].split() == ["label", "number", "prec", "recall", "Δ", "time", "[s]"]
    assert any(ln.startswith("average") for ln in lines)
    assert "2-fold cross-validation" in captured.out
    # the reduced Table II: two rows of the 50 % split
    t2 = [ln for ln in lines if ln.startswith("50%")]
    assert len(t2) == 2
    last = lines[-1]
    assert last.startswith(f"report: {(out / 'index.html').resolve()}")
    # progress on stderr: simulation, folds, Table II rows, figures
    for what in ("simulated", "fold 2/2", "Table II row 2/2", "figures written"):
        assert what in captured.err
    page = (out / "index.html").read_text(encoding="utf-8")
    imgs = re.findall(r"<img\b[^>]*>", page)
    assert len(imgs) >= 1 + 2 * 3  # shapelets, threshold and detection per class
    for tag in imgs:
        m = re.search(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', tag)
        assert m and base64.b64decode(m.group(1))[:8] == b"\x89PNG\r\n\x1a\n"
    assert "Reduced Table II" in page and "simulate_wiping(n_episodes=24, seed=0)" in page
    assert (out / "report.md").is_file() and (out / "model.json").is_file()

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("chromium is not installed: rendering not checked")
    shot = tmp_path / "shot.png"
    subprocess.run(
        [
            chromium,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1280,2000",
            f"--screenshot={shot}",
            (out / "index.html").as_uri(),
        ],
        capture_output=True,
        timeout=120,
        check=True,
    )
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_demo_marks_table2_rows_not_run_when_the_data_set_is_too_small(
    monkeypatch, tmp_path, capsys
):
    real = simulation.simulate_wiping
    monkeypatch.setattr(
        simulation,
        "simulate_wiping",
        lambda n_episodes, seed, **kw: real(n_episodes, seed, mix=MIX, **kw),
    )
    monkeypatch.setattr(cmd_demo, "TABLE1_PARAMS", SMALL)
    out = tmp_path / "d"
    rc = main(["demo", "--out", str(out), "--episodes", "16", "--folds", "2", "--quiet"])
    captured = capsys.readouterr()
    assert rc == 0
    assert captured.err == ""  # --quiet
    t2 = [ln for ln in captured.out.splitlines() if ln.startswith("10%")]
    assert len(t2) == 2 and all("not run" in ln for ln in t2)
    assert "Not run at 10% training (pruning cluster, both): train_fraction 0.1" in captured.out
    page = (out / "index.html").read_text(encoding="utf-8")
    assert '<h2 id="table2">Table II' in page and page.count(">not run</td>") == 2
    assert "Not run at 10% training" in page


def test_demo_refuses_an_out_path_that_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["demo", "--out", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err
