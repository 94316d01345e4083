"""``mtshapelets stream``: online event detection on a bag or on stdin.

Samples go through :class:`mtshapelets.StreamingDetector` and every event is
printed as one JSON line the moment it is confirmed::

    {"label": "wipe_start", "index": 812, "time_s": 32.48, "distance": 0.21,
     "latency_s": 1.28}

``index`` counts samples on the model's grid (rate ``--rate``, default the
model's) since the stream's first sample, ``time_s`` is the event's time in
seconds after that first sample and ``latency_s`` the confirmation latency
in seconds.  At the end of the input the events among the last samples are
printed too (the offline rule can decide them only then).

Clock (``--clock``):

* ``sensor``: samples are placed by their times (the CSV ``t`` column; in a
  bag the header stamps, else the receive times), so ``index`` and
  ``time_s`` are on the sensor clock.  Lost samples are filled in (linear
  interpolation onto the grid); two consecutive samples more than
  ``--max-gap`` seconds apart (default: twice the longest shapelet) reset the
  detector, which is reported on stdout as
  ``{"gap": true, "start_s": .., "end_s": .., "duration_s": .., "index": ..,
  "missing": ..}`` (times after the first sample, ``index`` of the first
  sample after the gap, ``missing`` grid samples in it) and on stderr.  A
  time that repeats or goes back is reported on stderr (``line N: ...``)
  and its sample skipped.
* ``samples``: every sample (every message) is the next grid sample and the
  ``t`` column is only checked to be a number (the behaviour before sample
  times were used).
* ``auto`` (default): ``sensor`` for a bag and for a model that stores its
  sampling rate (every model fitted from a ``db.csv`` or a data set with a
  rate); ``samples`` for a model fitted without a rate, which has no grid
  to place times on.

Input, one of:

* ``--bag FILE [--topic T]``: the ``WrenchStamped`` messages of a ROS bag
  (``--topic`` may be left out when the bag has exactly one such topic).
  By the clock ``sensor`` they are resampled by message time: placed on the
  grid of their nominal rate (``--bag-rate``, default: estimated from the
  stamps, lost messages counted), gaps filled or cut as above, each stretch
  brought to the model's rate with :func:`mtshapelets.resample`.  By
  ``samples``, by message count at the mean rate of the stamps.
* ``-`` (default) or a CSV file: lines ``t,fx,fy,fz[,tx,ty,tz]`` at the
  model's rate.  A model of 3 dimensions uses the forces (torques, if
  present, are ignored); a model of 6 needs all seven fields.  Blank lines,
  ``#`` comments and a header on line 1 are skipped; any other line that
  cannot be used is reported on stderr as ``line N: <problem>`` and skipped.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from collections.abc import Iterable, Iterator
from typing import IO, Any

import numpy as np

from mtshapelets.cli._online import (
    Printer,
    TimedFeed,
    add_max_gap_argument,
    add_rate_argument,
    count_cap_note,
    gap_note,
    model_rate,
    positive_rate,
    wrench_columns,
)

HELP = "detect events online: feed a bag or CSV lines on stdin, print events as JSON lines"

#: Samples fed per update when the whole recording is already in memory (a bag).
BAG_BLOCK = 256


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
    parser.add_argument(
        "--topic",
        metavar="T",
        help="topic of the wrench messages in --bag (default: the bag's only wrench topic)",
    )
    parser.add_argument(
        "--bag-rate",
        type=positive_rate,
        metavar="HZ",
        help="rate of the bag's messages in Hz (default: estimated from their stamps)",
    )
    add_rate_argument(parser)
    parser.add_argument(
        "--clock",
        choices=("auto", "sensor", "samples"),
        default="auto",
        help="place samples by their times (sensor) or count them (samples); auto: sensor "
        "for a bag or a model that stores its rate",
    )
    add_max_gap_argument(parser)


def _clock(args: argparse.Namespace, det: Any) -> str:
    """``"sensor"`` or ``"samples"`` (see the module docs)."""
    if args.clock != "auto":
        return args.clock
    if args.bag is not None:
        return "sensor"
    rate = getattr(det, "rate_", None)
    known = isinstance(rate, int | float) and math.isfinite(rate) and rate > 0
    return "sensor" if known else "samples"


def _csv_rows(
    lines: Iterable[str], n_dims: int, err: IO[str]
) -> Iterator[tuple[int, float, np.ndarray]]:
    """Parse ``t,v1..vD[,...]`` lines into (line number, t, values); report and skip bad ones."""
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
        yield no, values[0], np.array(values[1 : n_dims + 1])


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


def _read_bag(path: str, topic: str | None, n_dims: int) -> tuple[Any, np.ndarray]:
    """Read the recording and its values for a model of ``n_dims`` (forces or wrench)."""
    from mtshapelets.errors import DataError
    from mtshapelets.io import read_wrench_bag, wrench_topic

    if topic is None:
        try:
            topic = wrench_topic(path)
        except DataError as exc:
            raise DataError(
                f"--bag needs --topic T unless the bag has one wrench topic: {exc}"
            ) from None
    columns = wrench_columns(n_dims, "a wrench bag")
    rec = read_wrench_bag(path, topic)
    return rec, np.ascontiguousarray(rec.wrench[:, columns], dtype=np.float64)


def _bag_by_count(rec: Any, series: np.ndarray, rate: float, bag_rate: float | None) -> np.ndarray:
    """``--clock samples``: messages taken as uniform at their mean rate."""
    if bag_rate is None and series.shape[0] < 2:
        return series
    times = np.asarray(rec.times, dtype=np.float64)
    rate_in = bag_rate if bag_rate is not None else _stamp_rate(times, f"{rec.topic}")
    from mtshapelets import resample

    return np.ascontiguousarray(resample(series, rate_in, rate), dtype=np.float64)


def _stream_bag(args: argparse.Namespace, det: Any, rate: float, printer: Printer) -> None:
    rec, series = _read_bag(args.bag, args.topic, det.n_dims_)
    stream = det.stream()
    if _clock(args, det) == "samples":
        values = _bag_by_count(rec, series, rate, args.bag_rate)
        for start in range(0, values.shape[0], BAG_BLOCK):
            printer(stream.update(values[start : start + BAG_BLOCK]))
        printer(stream.finish())
        return
    from mtshapelets.errors import TimeStampWarning
    from mtshapelets.preprocessing import resample_stamped
    from mtshapelets.streaming import StreamingDetector

    max_gap = StreamingDetector.from_model(det, rate=rate, max_gap=args.max_gap).max_gap
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TimeStampWarning)
        segments = resample_stamped(rec.times, series, rate, rate_in=args.bag_rate, max_gap=max_gap)
    for w in caught:
        sys.stderr.write(f"{args.bag} {rec.topic}: {w.message}\n")
    times = rec.times
    t0 = float(times[0])
    cuts = np.flatnonzero(np.diff(times) > max_gap)
    for k, seg in enumerate(segments):
        if k:
            start, end = float(times[cuts[k - 1]]) - t0, float(times[cuts[k - 1] + 1]) - t0
            missing = seg.index - segments[k - 1].index - segments[k - 1].values.shape[0]
            printer.gap(start, end, seg.index, max(0, missing))
            sys.stderr.write(f"{args.bag} {rec.topic}: " + gap_note(start, end, max_gap) + "\n")

        def when(e: Any, seg: Any = seg) -> float:
            return float(seg.times[e.index]) - t0

        for a in range(0, seg.values.shape[0], BAG_BLOCK):
            printer(stream.update(seg.values[a : a + BAG_BLOCK]), seg.index, when)
        printer(stream.finish(), seg.index, when)


def _stream_csv(args: argparse.Namespace, det: Any, rate: float, printer: Printer) -> None:
    from mtshapelets.streaming import StreamingDetector

    sensor = _clock(args, det) == "sensor"
    stream = StreamingDetector.from_model(det, rate=rate, max_gap=args.max_gap)
    feed = TimedFeed(stream, printer, lambda note: sys.stderr.write(note + "\n"))
    src = _open_input(args.input)
    try:
        for no, t, row in _csv_rows(iter(src.readline, ""), stream.n_dims, sys.stderr):
            if sensor:
                feed.feed(row, t, f"line {no}")
            else:
                printer(stream.update(row))
    finally:
        if src is not sys.stdin:
            src.close()
    if sensor:
        feed.finish()
    else:
        printer(stream.finish())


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

    det = ShapeletEventDetector.load(args.model)
    rate = model_rate(det, args.rate)
    note = count_cap_note(det)
    if note is not None:
        sys.stderr.write(note + "\n")
    printer = Printer(sys.stdout, rate)
    # a reader that goes away (`| head`) ends the stream quietly in cli.main
    if args.bag is not None:
        _stream_bag(args, det, rate, printer)
    else:
        _stream_csv(args, det, rate, printer)
    return 0
