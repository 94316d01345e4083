r"""Measure the default learner's rules, alone and together (docs/decisions/learner-rules.md).

For each scenario and data-set seed: simulate the data set, split it into the
10 folds of ``cross_validate(ds, folds=10, seed=0)`` and, per fold, fit three
models on the training episodes: the paper's selection (``selection="gain"``)
and the count-based selection counted with each detection rule
(``selection="count"``, ``detection="minima"`` / ``"excursion"``).  Each
model is then scored on the test episodes with each detection rule it can
use, with and without the count cap (the caps are computed from the training
episodes exactly as ``fit`` does), so one fold gives the eight variants

    selection in {gain, count} x detection in {minima, excursion} x cap in {off, on}

(``gain / minima / off`` is ``method="paper"``; ``gain / minima / on``
is ``method="default"``, chosen by this measurement).  ``--fits`` picks the
fits (default: those three); ``nearest`` adds the selection against the
nearest other class (``selection="nearest"``, docs/decisions/nearest-class.md),
scored like the gain fit.  Counts are summed
over folds per class, as
``cross_validate`` does.  Each finished (scenario, seed) is appended as one
JSON line to ``--out``; ``--table`` prints the Markdown table of a file.

Usage::

    PYTHONPATH=src python scripts/measure_learner_rules.py --scenario default hard \
        --seeds 0 1 2 --out learner_rules.jsonl
    PYTHONPATH=src python scripts/measure_learner_rules.py --table learner_rules.jsonl

``--table`` takes several files: rows of one scenario and seed merge (their
variants joined), so a run of new fits only can be tabled beside old rows.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from _jsonl import read_rows, timed_row

from mtshapelets import ShapeletEventDetector
from mtshapelets._bank import SeriesBank
from mtshapelets.evaluation.metrics import EvaluationResult, _score
from mtshapelets.evaluation.splits import kfold_indices
from mtshapelets.learning.rules import fit_caps
from mtshapelets.simulation import simulate_wiping

#: (selection, detection used for counting) of the models fitted per fold, by name
ALL_FITS = {
    "gain": ("gain", None),
    "count-minima": ("count", "minima"),
    "count-excursion": ("count", "excursion"),
    "nearest": ("nearest", None),
}

#: the fits made without ``--fits``
FITS = ("gain", "count-minima", "count-excursion")


def _variants(selection: str, counted: str | None):
    """Return the (detection, cap) pairs a fitted model is scored with."""
    rules = ("minima", "excursion") if counted is None else (counted,)
    return [(rule, cap) for rule in rules for cap in (False, True)]


def _caps(det: ShapeletEventDetector, train, rule: str) -> dict[str, int]:
    """Return the caps ``fit`` computes with the count cap on and detection ``rule``."""
    det.set_params(detection=rule, count_cap=True)
    bank = SeriesBank(train.series, det.sigma_min_)
    found = SimpleNamespace(shapelets=det.shapelets_, counts={})
    return fit_caps(bank, train.labels, found, det.get_params())


def measure(scenario: str, seed: int, episodes: int, folds: int, params: dict, fits=FITS) -> dict:
    """One data set: summed counts per variant of the ``fits`` (names of :data:`ALL_FITS`)."""
    ds = simulate_wiping(episodes, seed=seed, scenario=scenario)
    parts: dict[str, list[EvaluationResult]] = {}
    fit_s: dict[str, list[float]] = {}
    sigmas: list[float] = []
    for train_idx, test_idx in kfold_indices(len(ds), folds, seed=0):
        train, test = ds.subset(train_idx), ds.subset(test_idx)
        for selection, counted in (ALL_FITS[f] for f in fits):
            det = ShapeletEventDetector(
                **params,
                method="paper",
                selection=selection,
                detection=counted or "minima",
                count_cap=False,
            )
            t0 = time.perf_counter()
            det.fit(train.series, train.labels)
            fit_s.setdefault(selection + "/" + str(counted), []).append(time.perf_counter() - t0)
            if selection == "gain":
                sigmas.append(float(det.sigma_min_))
            for rule, cap in _variants(selection, counted):
                det.count_caps_ = _caps(det, train, rule) if cap else {}
                det.set_params(detection=rule, count_cap=cap)
                key = f"{selection}/{rule}/{'cap' if cap else 'nocap'}"
                parts.setdefault(key, []).append(_score(det, test))
    out = {"scenario": scenario, "seed": seed, "episodes": episodes, "variants": {}}
    for key, evs in parts.items():
        ev = EvaluationResult.sum(evs)
        out["variants"][key] = {
            "precision": ev.average["precision"],
            "recall": ev.average["recall"],
            "classes": {
                c: {"precision": m.precision, "recall": m.recall} for c, m in ev.classes.items()
            },
        }
    out["fit_seconds"] = {k: float(np.mean(v)) for k, v in fit_s.items()}
    if sigmas:
        out["sigma_min"] = [min(sigmas), max(sigmas)]
    return out


#: the variants by the rule(s) they turn on, in the table's order
NAMES = {
    "gain/minima/nocap": "paper",
    "count/minima/nocap": "count selection alone",
    "gain/excursion/nocap": "excursion detection alone",
    "gain/minima/cap": "count cap alone (method='default')",
    "count/excursion/nocap": "count + excursion",
    "count/minima/cap": "count + cap",
    "gain/excursion/cap": "excursion + cap",
    "count/excursion/cap": "all three",
    "nearest/minima/nocap": "nearest selection alone",
    "nearest/minima/cap": "nearest + cap",
    "nearest/excursion/cap": "nearest + excursion + cap",
}


#: the paper's method: the variant the others are compared with
PAPER = "gain/minima/nocap"

#: the variants of the per-class table: paper, the chosen default (cap), all three rules
SHOWN = ("gain/minima/nocap", "gain/minima/cap", "count/excursion/cap")


def _fit_key(key: str) -> str:
    s, d, _ = key.split("/")
    return f"{s}/None" if s in ("gain", "nearest") else f"count/{d}"


def _class_mean(vs: list[dict], c: str, what: str) -> float:
    vals = [v["classes"][c][what] for v in vs if v["classes"].get(c, {}).get(what) is not None]
    return float(np.mean(vals)) if vals else float("nan")


def merge_rows(rows: list[dict]) -> list[dict]:
    """Join the rows of one (scenario, seed): variants and fit seconds, later rows last."""
    out: dict[tuple, dict] = {}
    for r in rows:
        key = (r["scenario"], r["seed"])
        if key not in out:
            out[key] = {**r, "variants": dict(r["variants"]), "fit_seconds": dict(r["fit_seconds"])}
        else:
            out[key]["variants"].update(r["variants"])
            out[key]["fit_seconds"].update(r["fit_seconds"])
    return list(out.values())


def _wins(vs: list[dict], paper: list[dict]) -> str:
    """``above/below`` paper over the seeds, for precision; recall."""
    out = []
    for what in ("precision", "recall"):
        up = sum(v[what] > b[what] + 1e-12 for v, b in zip(vs, paper, strict=True))
        down = sum(v[what] < b[what] - 1e-12 for v, b in zip(vs, paper, strict=True))
        out.append(f"{up}/{down}")
    return "; ".join(out)


def table(rows: list[dict], keys: tuple[str, ...] = tuple(NAMES), versus: str = PAPER) -> str:
    """Markdown: per scenario and variant, means (sd) over seeds, per-class minimum, fit time.

    Each of ``keys`` is compared seed by seed with the variant ``versus``.
    """
    lines = [
        "| scenario | rules | precision (sd) | recall (sd) | min class P | min class R | "
        f"fit [s] | seeds above / below {NAMES[versus].split(' (')[0]}: P; R | seeds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for sc in dict.fromkeys(r["scenario"] for r in rows):
        for key in keys:
            sel = [r for r in rows if r["scenario"] == sc and key in r["variants"]]
            if not sel:
                continue
            vs = [r["variants"][key] for r in sel]
            p = np.array([v["precision"] for v in vs])
            q = np.array([v["recall"] for v in vs])
            classes = vs[0]["classes"]
            minp = min(_class_mean(vs, c, "precision") for c in classes)
            minr = min(_class_mean(vs, c, "recall") for c in classes)
            fit = np.mean([r["fit_seconds"][_fit_key(key)] for r in sel])
            both = [r["variants"] for r in sel if versus in r["variants"]]
            wins = "-"
            if key != versus:
                wins = _wins([v[key] for v in both], [v[versus] for v in both])
            lines.append(
                f"| {sc} | {NAMES[key]} | {p.mean():.3f} ({p.std():.3f}) | "
                f"{q.mean():.3f} ({q.std():.3f}) | {minp:.3f} | {minr:.3f} | {fit:.2f} | "
                f"{wins} | {','.join(str(r['seed']) for r in sel)} |"
            )
    return "\n".join(lines)


def per_class(rows: list[dict], scenario: str, keys: tuple[str, ...]) -> str:
    """Markdown: per class, precision / recall of each variant, mean over seeds."""
    sel = [r for r in rows if r["scenario"] == scenario]
    keys = tuple(k for k in keys if any(k in r["variants"] for r in sel))
    if not sel or not keys:
        return ""
    head = " | ".join(f"{NAMES[k].split(' (')[0]} P | R" for k in keys)
    lines = [f"| class | {head} |", "|---|" + "---|---|" * len(keys)]
    for c in sorted(sel[0]["variants"][keys[0]]["classes"]):
        cells = []
        for k in keys:
            vs = [r["variants"][k] for r in sel if k in r["variants"]]
            cells += [f"{_class_mean(vs, c, what):.3f}" for what in ("precision", "recall")]
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the measurement or print the table of a results file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=["default", "hard"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    ap.add_argument("--episodes", type=int, default=460)
    ap.add_argument("--folds", type=int, default=10)
    ap.add_argument("--out", type=Path, default=Path("learner_rules.jsonl"))
    ap.add_argument("--n-jobs", type=int, default=1, help="kernel threads per fit")
    ap.add_argument("--fits", nargs="+", choices=list(ALL_FITS), default=list(FITS))
    ap.add_argument("--shown", nargs="+", default=list(SHOWN), help="variants of the class table")
    ap.add_argument(
        "--rows",
        nargs="+",
        choices=list(NAMES),
        default=None,
        help="variants of the table, over the seeds that hold them all and --versus",
    )
    ap.add_argument("--versus", choices=list(NAMES), default=PAPER, help="compare with this")
    ap.add_argument(
        "--table", type=Path, nargs="+", default=None, help="print the table of these files"
    )
    args = ap.parse_args(argv)
    if args.table is not None:
        rows = merge_rows(read_rows(*args.table))
        keys = tuple(NAMES)
        if args.rows is not None:
            keys = tuple(args.rows)
            rows = [r for r in rows if all(k in r["variants"] for k in (*keys, args.versus))]
        print(table(rows, keys, args.versus))
        for sc in dict.fromkeys(r["scenario"] for r in rows):
            print(f"\nper class, {sc}, mean over seeds:\n")
            print(per_class(rows, sc, tuple(args.shown)))
        return 0
    for seed in args.seeds:
        for sc in args.scenario:
            fits = tuple(args.fits)
            extra = {"n_jobs": args.n_jobs}
            row = timed_row(args.out, measure, sc, seed, args.episodes, args.folds, extra, fits)
            print(f"{sc} seed {seed}: {row['seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
