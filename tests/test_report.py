"""The report: its data model, Table II, HTML and Markdown from templates, CLI, browser."""

import base64
import hashlib
import io
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from mtshapelets import __version__
from mtshapelets.cli.main import main
from mtshapelets.dataset import Dataset, Episode
from mtshapelets.detector import ShapeletEventDetector
from mtshapelets.evaluation import count_windows, pruning_table, table2_rows
from mtshapelets.evaluation.splits import train_test_indices
from mtshapelets.io.dbcsv import save_db_csv
from mtshapelets.report import (
    Figure,
    Provenance,
    ReportConfig,
    ReportDocument,
    Section,
    Table,
    build_report,
    dataset_sha256,
    dataset_summary,
    render_html,
    render_markdown,
)
from toydata import toy_dataset

PARAMS = {"sl_max": 20, "n_lengths": 2, "w_ext": 5}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def ds():
    series, _labels, events = toy_dataset(seed=2, n=30)
    return Dataset(
        [
            Episode(s, events=e, name=f"ep{i}")
            for i, (s, e) in enumerate(zip(series, events, strict=True))
        ]
    )


@pytest.fixture(scope="module")
def report(ds, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    lines = []
    rep = build_report(
        ds,
        out,
        params=PARAMS,
        folds=3,
        table2=True,
        table2_fractions=(0.4, 0.8),
        progress=lines.append,
    )
    return rep, lines


def test_dataset_summary_counts(ds):
    s = dataset_summary(ds)
    assert s["episodes"] == 30 and s["dims"] == ["x", "y", "z"] and s["rate_hz"] == 25.0
    assert s["empty_episodes"] == sum(1 for lab in ds.labels if not lab)
    for c, v in s["classes"].items():
        assert v["events"] == sum(len(e.get(c, [])) for e in ds.events)
        assert v["episodes"] == sum(1 for lab in ds.labels if c in lab)
    n = [ep.n_samples for ep in ds]
    assert s["samples"] == {"min": min(n), "median": float(np.median(n)), "max": max(n)}
    assert s["duration_s"] == pytest.approx(sum(n) / 25.0)


def test_count_windows_equals_the_detectors_count(ds):
    det = ShapeletEventDetector(**PARAMS, pruning="both").fit(ds.series, ds.labels)
    assert count_windows(ds.series, ds.labels, PARAMS) == det.n_windows_
    det = ShapeletEventDetector(**PARAMS, pruning="none").fit(ds.series[:12], ds.labels[:12])
    assert count_windows(ds.series[:12], ds.labels[:12], PARAMS) == det.n_candidates_


def test_pruning_comparison_rows_share_one_split_and_skip_the_90_percent_no_pruning_row(ds, report):
    rep, all_lines = report
    rows = rep.table2
    lines = [ln for ln in all_lines if "Table II row" in ln]
    assert [(r.train_fraction, r.pruning) for r in rows] == [
        (f, m) for f in (0.4, 0.8) for m in ("none", "extrema", "cluster", "both")
    ]
    skipped = [r for r in rows if r.result is None]
    assert [(r.train_fraction, r.pruning) for r in skipped] == [(0.8, "none")]
    assert "only with --full" in skipped[0].skipped
    for frac in (0.4, 0.8):
        train, _ = train_test_indices(ds.labels, frac, 0)
        ran = [r for r in rows if r.train_fraction == frac and r.result is not None]
        for r in ran:
            assert r.result.folds[0].train == tuple(train.tolist())  # the same split
            assert r.windows == count_windows(
                [ds.series[i] for i in train], [ds.labels[i] for i in train], PARAMS
            )
            assert 0 < r.share <= 1
            assert r.fit_seconds > 0
        by = {r.pruning: r for r in ran}
        if "none" in by:
            assert by["none"].candidates == by["none"].windows  # every window
            assert by["both"].candidates < by["none"].candidates
        assert by["both"].candidates <= by["extrema"].candidates
    text = pruning_table(rows)
    assert "n/a (only with --full)" in text and "100%" in text
    assert len([ln for ln in lines if "Table II row" in ln]) == 2 * 7 + 1
    full = table2_rows(ds, PARAMS, fractions=(0.8,), modes=("none",), full=True)
    assert full[0].result is not None and full[0].share == 1.0


def test_report_files_and_self_contained_html(report):
    rep, lines = report
    out = rep.out_dir
    assert {p.name for p in out.iterdir()} >= {
        "index.html",
        "report.md",
        "results.json",
        "model.json",
        "figures",
    }
    page = rep.html.read_text(encoding="utf-8")
    imgs = re.findall(r"<img\b[^>]*>", page)
    assert len(imgs) == len(rep.figures) >= 1 + 2 * len(rep.model.classes_)
    from matplotlib.image import imread

    for tag in imgs:
        m = re.search(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', tag)
        assert m, f"image not embedded: {tag[:80]}"
        raw = base64.b64decode(m.group(1), validate=True)
        assert raw[:8] == PNG_MAGIC
        assert imread(io.BytesIO(raw)).shape[0] > 100  # decodes as an image
    # nothing is loaded from elsewhere: the page opens offline
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert "<link" not in page and "@import" not in page
    for heading in ("Data set", "Table I", "Table II", "Fig. 3", "Fig. 4", "Fig. 5"):
        assert heading in page
    assert "All rows of one training fraction use the same split (seed 0" in page
    # tables are real HTML tables with the numbers of the results: the data set,
    # Table I, Table II and the provenance
    assert page.count("<table>") == 4
    avg = rep.cv.average["precision"]
    assert f"{avg:.3f}" in page
    assert any("Table I" in ln for ln in lines) and any("figures written" in ln for ln in lines)


def test_markdown_references_the_png_files_and_json_has_the_numbers(report):
    rep, _ = report
    md = rep.markdown.read_text(encoding="utf-8")
    refs = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(refs) == len(rep.figures)
    for ref in refs:
        p = rep.out_dir / ref
        assert p.is_file() and p.read_bytes()[:8] == PNG_MAGIC
    assert "| label | number | prec | recall | Δ time [s] |" in md
    doc = json.loads(rep.results_json.read_text())
    assert doc["table1"] == json.loads(json.dumps(rep.cv.to_json_dict()))
    assert len(doc["table2"]) == 8 and doc["table2"][4]["skipped"] == "only with --full"
    assert [r["status"] for r in doc["table2"]].count("ok") == 7
    assert doc["table2"][4]["status"] == "skipped"
    assert doc["summary"]["episodes"] == 30
    det = ShapeletEventDetector.load(rep.model_json)
    assert det.shapelets_ == rep.model.shapelets_


def test_report_figures_show_the_model_fitted_on_all_episodes(ds, report):
    rep, _ = report
    det = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels)
    assert rep.model.shapelets_ == det.shapelets_
    names = {p.name for p in rep.figures}
    for c in det.classes_:
        assert f"threshold_{c}.png" in names and f"detection_{c}.png" in names
    assert "shapelets.png" in names


def _md_row(cells):
    return "| " + " | ".join(c.replace("|", r"\|") for c in cells) + " |"


def test_one_document_is_rendered_to_both_formats(report):
    rep, _ = report
    doc = rep.document
    keys = [s.key for s in doc.sections]
    assert keys[:3] == ["summary", "table1", "table2"]
    assert set(keys[3:]) <= {"shapelets", "thresholds", "detections", "episodes"}
    assert {"shapelets", "thresholds", "detections"} <= set(keys)
    md = rep.markdown.read_text(encoding="utf-8")
    page = rep.html.read_text(encoding="utf-8")
    for section in doc.sections:
        assert f"## {section.heading}\n" in md
        assert f'<h2 id="{section.key}">{section.heading}</h2>' in page
        for table in section.tables:
            # every row of the model is a row of both renderings
            assert _md_row(table.header) in md
            for row in table.rows:
                assert _md_row(row) in md
                html_row = "".join(
                    f'<td class="{a}">{c}</td>' for c, a in zip(row, table.align, strict=True)
                )
                assert html_row.replace("&", "&amp;") in page.replace("\n", "")
            for note in table.notes:
                assert note in md
    t1 = doc.section("table1").tables[0]
    assert t1.header == ("label", "number", "prec", "recall", "Δ time [s]")
    assert t1.rows[-1][0] == "average" and t1.notes[-1] == rep.cv.describe()
    assert [f.file for f in doc.figures] == [
        p.relative_to(rep.out_dir).as_posix() for p in rep.figures
    ]
    for f in doc.figures:
        assert f"![{f.title}]({f.file})" in md and f"*{f.title}:* {f.caption}" in md
        assert f'<img alt="{f.title}" src="data:image/png;base64,' in page
    with pytest.raises(KeyError, match="table9"):
        doc.section("table9")


def test_provenance_is_in_the_model_both_renderings_and_the_json(ds, report):
    rep, _ = report
    prov = rep.document.provenance
    assert prov.version == __version__ and prov.versions["numpy"] == np.__version__
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00", prov.created)
    assert prov.command == "" and prov.data_file is None and prov.data_sha256 is None
    assert prov.dataset_sha256 == dataset_sha256(ds) and len(prov.dataset_sha256) == 64
    assert prov.parameters["table1"] == {**rep.cv.params, "folds": 3, "seed": 0}
    assert prov.parameters["table2"]["fractions"] == [0.4, 0.8]
    assert prov.parameters["model"]["sl_max"] == 20 and prov.parameters["seed"] == 0
    md = rep.markdown.read_text(encoding="utf-8")
    page = rep.html.read_text(encoding="utf-8")
    assert "## Provenance" in md and '<h2 id="provenance">Provenance</h2>' in page
    for text in (md, page):
        assert prov.dataset_sha256 in text and prov.created in text
        assert "(library call)" in text
        assert f"mtshapelets {__version__}" in text
    doc = json.loads(rep.results_json.read_text())
    assert doc["provenance"] == json.loads(json.dumps(prov.to_json_dict()))
    # the same data in another order of its labels' dict gives the same digest; other data not
    assert dataset_sha256(ds.subset(range(29))) != prov.dataset_sha256


def test_html_escapes_every_string_and_markdown_keeps_the_text(report, tmp_path):
    rep, _ = report
    png = rep.figures[0]
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "f.png").write_bytes(png.read_bytes())
    nasty = "<script>alert('x')</script> & co"
    fig = Figure("f", "shapelets", "figures/f.png", "a <b>bold</b> title", f"caption {nasty}")
    table = Table(("label", "n"), (("<img src=x onerror=y>", "1|2"),), notes=("`a<b` & c",))
    doc = ReportDocument(
        title=nasty,
        intro=(f"intro {nasty}",),
        sections=(Section("s", f"heading {nasty}", (f"par {nasty}",), (table,), (fig,)),),
        provenance=Provenance.now(command=f"mtshapelets report '{nasty}'"),
    )
    page = render_html(doc, tmp_path)
    assert "<script>" not in page and "<img src=x" not in page and "<b>bold</b>" not in page
    # in the title, h1, intro, h2, paragraph, caption and the command of the provenance
    assert page.count("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co") == 7
    assert '<td class="l">&lt;img src=x onerror=y&gt;</td>' in page
    assert "<code>a&lt;b</code> &amp; c" in page  # `code` spans only, of escaped text
    assert '<img alt="a &lt;b&gt;bold&lt;/b&gt; title" src="data:image/png;base64,' in page
    md = render_markdown(doc)
    assert md.startswith(f"# {nasty}\n")
    assert r"| <img src=x onerror=y> | 1\|2 |" in md  # a pipe in a cell is escaped
    assert "![a <b>bold</b> title](figures/f.png)" in md


def test_report_config_rejects_unknown_options_and_figures(ds, report, tmp_path):
    rep, _ = report
    with pytest.raises(TypeError, match="colour"):
        build_report(ds, tmp_path, cv=rep.cv, model=rep.model, colour="red")
    with pytest.raises(ValueError, match="unknown figures"):
        ReportConfig(figures=("fig9",))
    cfg = ReportConfig(params=PARAMS, title="one")
    assert cfg.with_options({"title": "two"}).title == "two" and cfg.title == "one"
    assert cfg.pruning_params == PARAMS  # Table II uses the given parameters


def test_report_accepts_a_sweep_for_fig6(ds, tmp_path):
    doc = {
        "grid": {"d_max": [0.3, 0.5]},
        "design": "one-at-a-time",
        "split": {"folds": 2},
        "points": [
            {
                "varied": {"d_max": d},
                "average": {"precision": p, "recall": 1.0},
                "mean_fit_seconds": 1.0,
            }
            for d, p in ((0.3, 0.9), (0.5, 0.95))
        ],
    }
    det = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels)
    rep = build_report(
        ds, tmp_path, params=PARAMS, folds=2, model=det, sweep=doc, figures=("sweep", "shapelets")
    )
    assert [p.name for p in rep.figures] == ["shapelets.png", "sweep.png"]
    page = rep.html.read_text(encoding="utf-8")
    assert "Fig. 6" in page and "Fig. 3" not in page
    assert "Table II" not in page
    with pytest.raises(ValueError, match="unknown figures"):
        build_report(ds, tmp_path, cv=rep.cv, model=det, figures=("fig9",))
    md = rep.markdown.read_text(encoding="utf-8")
    assert "![Parameter influence (Fig. 6)](figures/sweep.png)" in md


def test_cli_report(ds, tmp_path, capsys):
    data = tmp_path / "db.csv"
    save_db_csv(ds, data)
    model = tmp_path / "model.json"
    ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels).save(model)
    out = tmp_path / "rep"
    rc = main(
        [
            "report",
            str(data),
            "--out",
            str(out),
            "--folds",
            "2",
            "--model",
            str(model),
            "--sl-max",
            "20",
            "--n-lengths",
            "2",
            "--w-ext",
            "5",
        ]
    )
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert (out / "index.html").is_file() and (out / "report.md").is_file()
    assert captured.out.strip().splitlines()[-1] == f"report: {(out / 'index.html').resolve()}"
    assert "fold 2/2" in captured.err
    doc = json.loads((out / "results.json").read_text())
    assert doc["table1"]["params"]["sl_max"] == 20 and doc["table2"] == []
    # the figures show the given model, not a new fit
    assert ShapeletEventDetector.load(out / "model.json").shapelets_ == (
        ShapeletEventDetector.load(model).shapelets_
    )
    assert "fitting the model" not in captured.err
    prov = doc["provenance"]
    assert prov["command"].startswith(f"mtshapelets report {data} --out {out} --folds 2")
    assert prov["data_file"] == str(data)
    assert prov["data_sha256"] == hashlib.sha256(data.read_bytes()).hexdigest()
    assert prov["data_sha256"] in (out / "index.html").read_text(encoding="utf-8")


def test_cli_report_table2_on_a_small_file_marks_the_rows_that_cannot_run(ds, tmp_path, capsys):
    # 10 % of 30 episodes cannot hold every class in 3 training episodes: those four rows
    # are not run, the 90 % rows are, and the whole report is written
    data = tmp_path / "db.csv"
    save_db_csv(ds, data)
    out = tmp_path / "rep"
    small = ["--sl-max", "20", "--n-lengths", "2", "--w-ext", "5"]
    rc = main(["report", str(data), "--out", str(out), "--folds", "2", "--table2", *small])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    doc = json.loads((out / "results.json").read_text())
    status = [(r["train_fraction"], r["pruning"], r["status"]) for r in doc["table2"]]
    assert status == [(0.1, m, "not run") for m in ("none", "extrema", "cluster", "both")] + [
        (0.9, "none", "skipped"),
        (0.9, "extrema", "ok"),
        (0.9, "cluster", "ok"),
        (0.9, "both", "ok"),
    ]
    reason = doc["table2"][0]["skipped"]
    assert reason.startswith("train_fraction 0.1 gives 3 training episodes")
    page = (out / "index.html").read_text(encoding="utf-8")
    assert page.count('<td class="r notrun">not run</td>') == 4
    assert f"Not run at 10% training (pruning none, extrema, cluster, both): {reason}" in page
    imgs = re.findall(r'<img alt="[^"]*" src="data:image/png;base64,', page)
    assert len(imgs) == len(list((out / "figures").glob("*.png"))) >= 7
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "| 10% |  |  | n/a | not run | n/a | n/a |" in md
    assert "Table II row 4/8 (train 10%, pruning both): not run: train_fraction" in captured.err


@pytest.mark.parametrize(
    ("extra", "message"),
    [(["--full"], "--full needs --table2"), (["--sweep", "missing.json"], "missing.json")],
)
def test_cli_report_errors(ds, tmp_path, capsys, extra, message):
    data = tmp_path / "db.csv"
    save_db_csv(ds, data)
    rc = main(["report", str(data), "--out", str(tmp_path / "o"), *extra])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and len(err.strip().splitlines()) == 1


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

#: Appended to a copy of the page: after loading, count images that decoded.
_PROBE = (
    "<script>window.addEventListener('load',function(){var im=Array.from(document.images);"
    "document.body.setAttribute('data-images',im.length+'/'+im.filter(function(i){"
    "return i.complete&&i.naturalWidth>0;}).length);});</script></body>"
)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")
def test_html_renders_in_headless_chromium_with_every_image_loaded(report, tmp_path):
    rep, _ = report
    probe = tmp_path / "probe.html"
    probe.write_text(
        rep.html.read_text(encoding="utf-8").replace("</body>", _PROBE), encoding="utf-8"
    )
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"]
    dom = subprocess.run(
        [CHROMIUM, *flags, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    m = re.search(r'data-images="(\d+)/(\d+)"', dom.stdout)
    assert m, dom.stderr[-2000:]
    assert int(m.group(1)) == len(rep.figures) == int(m.group(2))
    shot = tmp_path / "shot.png"
    subprocess.run(
        [CHROMIUM, *flags, "--window-size=1280,2400", f"--screenshot={shot}", rep.html.as_uri()],
        capture_output=True,
        timeout=120,
        check=True,
    )
    from matplotlib.image import imread

    img = imread(shot)
    assert img.shape[:2] == (2400, 1280)
    assert (img[..., :3] < 0.9).any(axis=2).mean() > 0.02  # text and figures, not blank


def test_cli_report_compare_shows_both_learners_on_the_folds_of_table1(ds, tmp_path, capsys):
    from mtshapelets.evaluation import cross_validate

    data = tmp_path / "db.csv"
    save_db_csv(ds, data)
    out = tmp_path / "rep"
    flags = ["--folds", "2", "--sl-max", "20", "--n-lengths", "2", "--w-ext", "5"]
    rc = main(["report", str(data), "--out", str(out), "--compare", *flags])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert "comparison: 2-fold cross-validation, method=paper" in captured.err
    doc = json.loads((out / "results.json").read_text())
    compared = doc["comparison"]
    assert list(compared) == ["paper", "default"]
    # Table I ran the default learner; it is not run again, the paper's method is
    assert compared["default"] == doc["table1"]
    paper = cross_validate(ds, {**PARAMS, "method": "paper"}, folds=2, seed=0)
    expected = json.loads(json.dumps(paper.to_json_dict()))
    assert {k: v for k, v in compared["paper"].items() if k != "fit_seconds"} == {
        k: v for k, v in expected.items() if k != "fit_seconds"
    }
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "## The learners side by side" in md
    assert "| label | number | prec paper | recall paper | prec default | recall default |" in md
    avg = paper.evaluation.average
    assert f"| average | - | {avg['precision']:.3f} | {avg['recall']:.3f} |" in md
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "The learners side by side" in html and "prec default" in html
