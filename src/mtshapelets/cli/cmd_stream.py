"""``mtshapelets stream``: online event detection on a bag or on stdin.

Samples go through :class:`mtshapelets.StreamingDetector` and every event is
printed as one JSON line the moment it is confirmed::

    {"label": "wipe_start", "index": 812, "time_s": 32.48, "distance": 0.21,
     "latency_s": 1.28}

``index`` counts samples at the model's rate since the stream began,
``time_s = index / rate`` and ``latency_s`` is the confirmation latency in
seconds.  At the end of the input the events among the last samples are
printed too (the offline rule can decide them only then).

Input, one of:

* ``--bag FILE --topic T``: the ``WrenchStamped`` messages of a ROS bag;
  their rate (``--bag-rate``, default: the mean rate of the stamps, snapped
  to whole Hz when within rounding noise) is brought to the model's with
  :func:`mtshapelets.resample`.
* ``-`` (default) or a CSV file: lines ``t,fx,fy,fz[,tx,ty,tz]``, already at
  the model's rate (``t`` is checked to be a number and otherwise unused).
  A model of 3 dimensions uses the forces (torques, if present, are
  ignored); a model of 6 needs all seven fields.  Blank lines, ``#``
  comments and a header on line 1 are skipped; any other line that cannot
  be used is reported on stderr as ``line N: <problem>`` and skipped.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Iterable, Iterator
from typing import IO, Any

import numpy as np

HELP = "detect events online: feed a bag or CSV lines on stdin, print events as JSON lines"

#: Samples fed per update when the whole recording is already in memory (a bag).
BAG_BLOCK = 256


def _rate(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive rate in Hz, got {text!r}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``stream``."""
    parser.add_argument("model", metavar="MODEL.json", help="fitted model (mtshapelets fit)")
    parser.add_argument(
        "input",
        metavar="CSV",
        nargs="?",
        default="-",
        help="CSV lines t,fx,fy,fz[,tx,ty,tz] at the model's rate; '-' (default) reads stdin",
    )
    parser.add_argument("--bag", metavar="FILE", help="read WrenchStamped messages from a ROS bag")
    parser.add_argument("--topic", metavar="T", help="topic of the wrench messages in --bag")
    parser.add_argument(
        "--bag-rate",
        type=_rate,
        metavar="HZ",
        help="rate of the bag's messages in Hz (default: estimated from their stamps)",
    )
    parser.add_argument(
        "--rate",
        type=_rate,
        metavar="HZ",
        help="sampling rate of the model in Hz (default: the model's, else 25)",
    )


def _model_rate(det: Any, override: float | None) -> float:
    if override is not None:
        return override
    from mtshapelets._config import DEFAULT_RATE_HZ

    for name in ("rate_", "rate"):
        value = getattr(det, name, None)
        if isinstance(value, int | float) and math.isfinite(value) and value > 0:
            return float(value)
    return DEFAULT_RATE_HZ


class _Printer:
    """Write events as JSON lines, flushing each so a pipe sees it at once."""

    def __init__(self, out: IO[str], rate: float) -> None:
        self.out = out
        self.rate = rate
        self.count = 0

    def __call__(self, events: Iterable[Any]) -> None:
        for e in events:
            rec = {
                "label": e.label,
                "index": int(e.index),
                "time_s": e.index / self.rate,
                "distance": float(e.distance),
                "latency_s": e.latency / self.rate,
            }
            self.out.write(json.dumps(rec) + "\n")
            self.out.flush()
            self.count += 1


def _csv_rows(lines: Iterable[str], n_dims: int, err: IO[str]) -> Iterator[np.ndarray]:
    """Parse ``t,v1..vD[,...]`` lines; report and skip the ones that cannot be used."""
    allowed = {n_dims + 1}
    if n_dims == 3:
        allowed.add(7)  # a full wrench: use the forces
    want = " or ".join(str(a) for a in sorted(allowed))
    for no, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        if no == 1 and fields[0][:1].isalpha() and not _is_number(fields[0]):
            continue  # header such as "t,fx,fy,fz"
        if len(fields) not in allowed:
            err.write(f"line {no}: expected {want} comma-separated fields, got {len(fields)}\n")
            continue
        try:
            values = [float(f) for f in fields]
        except ValueError:
            bad = next(f for f in fields if not _is_number(f))
            err.write(f"line {no}: {bad!r} is not a number\n")
            continue
        if not all(math.isfinite(v) for v in values):
            col = next(i for i, v in enumerate(values) if not math.isfinite(v))
            err.write(f"line {no}: field {col + 1} is {fields[col]!r}, not a finite number\n")
            continue
        yield np.array(values[1 : n_dims + 1])


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _stamp_rate(times: np.ndarray, where: str) -> float:
    """Mean message rate of increasing stamps, snapped to whole Hz within rounding noise."""
    from mtshapelets.errors import DataError

    span = float(times[-1] - times[0]) if times.shape[0] > 1 else 0.0
    if not span > 0:
        raise DataError(f"{where}: no increasing time stamps to take a rate from (use --bag-rate)")
    rate = (times.shape[0] - 1) / span
    # stamps in float seconds carry ~1e-7 s of rounding: 100 Hz reads 100.00000x
    nearest = round(rate)
    if nearest > 0 and abs(rate - nearest) <= 1e-5 * rate:
        rate = float(nearest)
    return rate


def _bag_series(
    path: str, topic: str, n_dims: int, rate: float, bag_rate: float | None
) -> np.ndarray:
    from mtshapelets.errors import DataError
    from mtshapelets.io import read_wrench_bag

    rec = read_wrench_bag(path, topic)
    if n_dims == 3:
        series = np.asarray(rec.forces, dtype=np.float64)
    elif n_dims == 6:
        series = np.hstack([rec.forces, rec.torques]).astype(np.float64)
    else:
        raise DataError(
            f"the model has {n_dims} dimensions; a wrench bag gives 3 (forces) or 6 (wrench)"
        )
    if bag_rate is None and series.shape[0] < 2:
        return series
    times = np.asarray(rec.times, dtype=np.float64)
    rate_in = bag_rate if bag_rate is not None else _stamp_rate(times, f"{path} {topic}")
    from mtshapelets import resample

    return np.ascontiguousarray(resample(series, rate_in, rate), dtype=np.float64)


def _open_input(name: str) -> IO[str]:
    if name == "-":
        return sys.stdin
    return open(name, encoding="utf-8", newline="")  # closed by run()


def run(args: argparse.Namespace) -> int:
    """Run ``stream``: feed the samples through the model's streaming detector."""
    from mtshapelets.detector import ShapeletEventDetector

    if args.bag is not None and args.input != "-":
        raise ValueError("give either --bag FILE or a CSV input, not both")
    if args.bag is None and args.topic is not None:
        raise ValueError("--topic needs --bag FILE")
    if args.bag is None and args.bag_rate is not None:
        raise ValueError("--bag-rate needs --bag FILE")
    if args.bag is not None and args.topic is None:
        raise ValueError("--bag needs --topic T (the topic of the WrenchStamped messages)")

    det = ShapeletEventDetector.load(args.model)
    rate = _model_rate(det, args.rate)
    stream = det.stream()
    printer = _Printer(sys.stdout, rate)
    try:
        if args.bag is not None:
            series = _bag_series(args.bag, args.topic, stream.n_dims, rate, args.bag_rate)
            for start in range(0, series.shape[0], BAG_BLOCK):
                printer(stream.update(series[start : start + BAG_BLOCK]))
        else:
            src = _open_input(args.input)
            try:
                for row in _csv_rows(iter(src.readline, ""), stream.n_dims, sys.stderr):
                    printer(stream.update(row))
            finally:
                if src is not sys.stdin:
                    src.close()
        printer(stream.finish())
    except BrokenPipeError:
        # the reader went away (e.g. `| head`): stop quietly
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return 0
    return 0
