"""``mtshapelets detect MODEL.json DATA``: events per episode."""

from __future__ import annotations

import argparse

from mtshapelets.cli._common import check_output_path, load_dataset, write_json

HELP = "detect events in every episode of a db.csv file with a fitted model"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of ``detect``."""
    parser.add_argument("model", metavar="MODEL.json", help="a model written by 'fit'")
    parser.add_argument("data", metavar="DATA", help="recordings (db.csv format)")
    parser.add_argument("--json", metavar="OUT", help="also write the events as JSON")


def run(args: argparse.Namespace) -> int:
    """Print one line per event; optionally write JSON."""
    from mtshapelets.detector import ShapeletEventDetector

    if args.json:
        check_output_path(args.json)
    det = ShapeletEventDetector.load(args.model)
    ds = load_dataset(args.data)
    if ds.n_dims != det.n_dims_:
        raise ValueError(
            f"{args.data} has {ds.n_dims} dimensions, the model was fitted on {det.n_dims_}"
        )
    out = []
    for i, series in enumerate(ds.series):
        events = det.detect(series)
        rows = [
            {
                "label": e.label,
                "index": e.index,
                "time_s": e.index / ds.rate,
                "distance": e.distance,
            }
            for e in events
        ]
        out.append({"episode": i, "n_samples": int(series.shape[0]), "events": rows})
        for r in rows:
            print(
                f"episode {i:4d}  {r['label']:20s} index {r['index']:5d}  "
                f"t {r['time_s']:8.2f} s  distance {r['distance']:.4f}"
            )
    if args.json:
        write_json(
            args.json,
            {"model": str(args.model), "data": str(args.data), "rate": ds.rate, "episodes": out},
        )
    return 0
