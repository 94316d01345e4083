"""The ROS 2 node (``mtshapelets ros2``) over DDS: added latency, the input it keeps up with.

Three processes on the loopback interface (``mtshapelets.ros2.local``): a
publisher that sends one ``WrenchStamped`` per sample at a fixed wall-clock
rate and records when each ``write`` returned (``time.monotonic_ns``, one
clock for every process of the machine), the node, and this process, which
reads the node's event lines and records when each arrived.

* **Added latency**: for every event confirmed by a sample (not by the end of
  a run), the arrival of its line here minus the moment the sample that
  confirmed it (``index + latency``) was published; median and 99th
  percentile, at 1 kHz and 2 kHz input.
* **Highest input rate sustained**: rates doubling from 1 kHz, 4 s each; a
  rate is sustained when every event of the run arrived (the library's
  detector on the same samples is the reference), no sample was lost on the
  way (the node notes none missing), the publisher kept the pace (90 %) and
  the latency at the end of the run (the median of its last fifth of events)
  is within 10 ms: a node that falls behind builds a backlog that grows all
  the run, while the spikes of a shared machine come and go.  For the
  default ``--block`` and feeding message by message (``--block 1``).
* **Baseline**: the same runs against a bare relay (the node's subscription
  and line writer, no detector; a line every 50th message): what DDS, Python
  and the machine cost by themselves.
* The node's CPU use at each rate (``psutil``, when installed).

The model: 10 classes (the simulator's Table I classes, lengths up to 50
samples on 1-3 of 3 dimensions), fitted on simulated episodes; the signal:
those episodes back to back.  The node runs it on a grid of
:data:`MODEL_RATE` Hz (``--rate``), the stamps of every run are spaced for
that grid, and only the wall-clock pace of the publisher changes: the node
does the same work at every rate.  ``--quick`` (``run(True)``): a smaller
model, 2 s runs, 1 and 2 kHz only, no ``--block 1``.

Run alone with ``python -m benchmarks.bench_ros2 [--full]``.
"""

from __future__ import annotations

import argparse
import gc
import json
import signal
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: the grid the node runs the model on (--rate): stamps are 1/MODEL_RATE apart
MODEL_RATE = 2000.0
DOMAIN = 210
TOPIC, EVENTS = "/bench/wrench", "/bench/contact_events"
LATENCY_RATES = (1000.0, 2000.0)
LADDER = (1000.0, 2000.0, 4000.0, 8000.0, 16000.0, 32000.0)
#: the latency at the end of a run (median of its last fifth of events) of a node that keeps up
MAX_TAIL_MS = 10.0
#: the relay (the baseline) answers every RELAY_EVERY-th message
RELAY_EVERY = 50
#: seconds of sensor clock between two runs: each run is a series of its own
RUN_GAP_S = 1000.0


# ------------------------------------------------------------------ publisher
def publisher_main(spec_path: str) -> None:
    """The publisher process: publish the signal at a wall-clock rate, record the times."""
    from mtshapelets.ros2.dds import Session, WrenchPublisher
    from mtshapelets.ros2.player import play, timeline

    spec = json.loads(Path(spec_path).read_text(encoding="utf-8"))
    x = np.load(spec["signal"])[: spec["n"]]
    session = Session(spec["domain"])
    pub = WrenchPublisher(session, spec["topic"])
    if not pub.wait_for_subscribers(1, 30.0):
        raise SystemExit("no subscriber in 30 s")
    time.sleep(0.5)
    sent = np.zeros(x.shape[0], dtype=np.int64)
    count = [0]
    write = pub.publish

    def publish(ns: int, wrench: np.ndarray) -> None:
        write(ns, wrench)
        sent[count[0]] = time.monotonic_ns()
        count[0] += 1

    tl = timeline([(np.arange(x.shape[0]) / MODEL_RATE, x)], episode_gap=0.0)
    stats = play(tl, publish, rate_factor=spec["rate"] / MODEL_RATE, stamp0_ns=spec["stamp0_ns"])
    np.save(spec["out"], sent[: count[0]])
    print(json.dumps({"n": stats.n_published, "wall_s": stats.wall_s, "lag_s": stats.max_lag_s}))


def _publisher(spec: dict[str, Any], folder: Path, env: dict[str, str]) -> Any:
    from mtshapelets.ros2.local import Process

    path = folder / f"spec-{spec['run']}.json"
    path.write_text(json.dumps(spec), encoding="utf-8")
    code = (
        f"import sys; sys.path.insert(0, {str(ROOT)!r}); "
        f"from benchmarks.bench_ros2 import publisher_main; publisher_main({str(path)!r})"
    )
    return Process([sys.executable, "-c", code], env)


# ---------------------------------------------------------------------- setup
def _model(folder: Path, quick: bool) -> tuple[Path, Any, np.ndarray]:
    """Fit the 10-class model; return its file, the detector and the signal (n, 3)."""
    import mtshapelets as mts

    ds = mts.simulate_wiping(n_episodes=40 if quick else 80, seed=0)
    det = mts.ShapeletEventDetector(
        sl_max=30 if quick else 50, n_lengths=2 if quick else 3, w_ext=10, count_cap=False
    )
    det.fit(ds)
    path = folder / "model.json"
    det.save(path)
    signal_ = np.ascontiguousarray(np.concatenate(ds.series), dtype=np.float64)
    return path, det, signal_


def _expected(det: Any, x: np.ndarray) -> list[tuple[str, int, int]]:
    """(label, index, confirming sample) of the events the samples confirm (not the end)."""
    from mtshapelets.streaming import StreamingDetector

    stream = StreamingDetector.from_model(det, rate=MODEL_RATE)
    events = stream.update(x)
    return [(e.label, e.index, e.index + e.latency) for e in events]


def relay_main(domain: int, every: int) -> None:
    """The baseline process: DDS and the machine alone, no detector.

    Reads the wrench topic with the node's subscription and publishes a line
    shaped like an event for every ``every``-th message of a run (a run
    starts at a stamp more than a second after the last: a gap line), with
    the node's line writer.  Runs until SIGINT or SIGTERM.
    """
    from mtshapelets.cli.cmd_ros2 import install_stop
    from mtshapelets.ros2.dds import LinePublisher, Session, WrenchSubscription

    session = Session(domain)
    sub = WrenchSubscription(session, TOPIC)
    pub = LinePublisher(session, EVENTS)
    sys.stderr.write(f"relay: {TOPIC} -> {EVENTS}\n")
    sys.stderr.flush()
    stop, _ = install_stop()
    last, k = None, 0
    while not stop.is_set():
        if not sub.wait(0.1):
            continue
        stamps, _w = sub.take(64)
        for ns in stamps.tolist():
            if last is None or ns - last > 10**9:
                k = 0
                pub.publish('{"gap": true, "index": 0}')
            last = ns
            if k % every == every - 1:
                pub.publish(json.dumps({"label": "relay", "index": k, "latency_s": 0.0}))
            k += 1


class _Bench:
    """One process under test (the node, or the relay), one line subscription; runs
    publishers against it one after the other.

    ``expected(n)`` gives the events the first ``n`` samples confirm:
    ``(label, index, index of the confirming sample)``.
    """

    def __init__(self, argv: list[str], expected: Any, folder: Path, domain: int) -> None:
        from mtshapelets.ros2 import loopback_config
        from mtshapelets.ros2.dds import LineSubscription, Session
        from mtshapelets.ros2.local import Process, loopback_env

        self.folder, self.domain, self.expected_of = folder, domain, expected
        self.env = loopback_env()
        self.session = Session(self.domain, loopback_config())
        self.sub = LineSubscription(self.session, EVENTS)
        self.node = Process(argv, self.env)
        try:
            self.node.wait_for(r" -> ", timeout=120, stream="stderr")
        except BaseException:
            self.node.kill()
            raise
        self.runs = 0
        self.base = 0  # grid index of the current run's first sample (the last gap line)
        self.expected: dict[int, list[tuple[str, int, int]]] = {}
        self.n_signal = int(np.load(folder / "signal.npy", mmap_mode="r").shape[0])

    def run(self, rate: float, seconds: float) -> dict[str, Any]:
        """Publish ``seconds`` of input at ``rate`` Hz; return the run's figures."""
        n = min(self.n_signal, max(200, int(rate * seconds)))
        if n not in self.expected:
            self.expected[n] = self.expected_of(n)
        spec = {
            "run": self.runs,
            "domain": self.domain,
            "topic": TOPIC,
            "signal": str(self.folder / "signal.npy"),
            "n": n,
            "rate": rate,
            "stamp0_ns": 1_700_000_000 * 10**9 + int(self.runs * RUN_GAP_S * 1e9),
            "out": str(self.folder / f"sent-{self.domain}-{self.runs}.npy"),
        }
        first = self.runs == 0
        self.runs += 1
        notes_before = len(self.node.stderr)
        cpu0 = _cpu(self.node.pid)
        lines = []
        with _publisher(spec, self.folder, self.env) as pub:
            while pub.returncode is None:
                lines += self.sub.take(0.05)
            lines += self.sub.take(0.0)
            if pub.wait(timeout=60) != 0:
                raise RuntimeError("publisher failed: " + "\n".join(pub.stderr[-5:]))
            stats = json.loads(pub.stdout[-1])
        end = time.monotonic() + 1.0
        while time.monotonic() < end:  # the last lines of the run
            lines += self.sub.take(0.05)
        cpu1 = _cpu(self.node.pid)
        sent = np.load(spec["out"])
        fig = self._figures(rate, n, sent, lines, stats, first)
        fig["node_cpu_percent"] = _cpu_percent((cpu0, cpu1))
        notes = self.node.stderr[notes_before:]
        fig["lost"] = any("missing" in s and "filled in" in s for s in notes)
        return _verdict(fig)

    def _figures(self, rate, n, sent, lines, stats, first):
        got = []
        in_run = first  # lines before this run's gap line end the run before
        for text, recv_ns in lines:
            rec = json.loads(text)
            if rec.get("gap"):
                self.base, in_run = rec["index"], True
                continue
            if "label" not in rec or not in_run:
                continue
            index = rec["index"] - self.base
            confirm = index + round(rec["latency_s"] * MODEL_RATE)
            if confirm < n - 1:  # confirmed by a sample, not by the end of the run
                got.append((rec["label"], index, confirm, recv_ns))
        expected = [e for e in self.expected[n] if e[2] < n - 1]
        lat_ms = np.array([(g[3] - sent[g[2]]) / 1e6 for g in got if g[2] < sent.shape[0]])
        achieved = stats["n"] / stats["wall_s"] if stats["wall_s"] > 0 else float("nan")
        # a process that cannot keep up has a backlog that grows all the run: the
        # latency at its end (median of the last fifth of the events) tells, spikes do not
        tail = lat_ms[len(lat_ms) * 4 // 5 :]
        return {
            "rate_hz": rate,
            "achieved_hz": achieved,
            "n_samples": n,
            "events": len(got),
            "events_expected": len(expected),
            "complete": [g[:3] for g in got] == expected,
            "publisher_max_lag_ms": stats["lag_s"] * 1e3,
            "latency_ms_median": _stat(np.median, lat_ms),
            "latency_ms_p99": _stat(lambda a: np.percentile(a, 99), lat_ms),
            "latency_ms_max": _stat(np.max, lat_ms),
            "latency_ms_tail_median": _stat(np.median, tail),
        }

    def close(self) -> list[str]:
        rc = self.node.stop(signal.SIGINT, timeout=30)
        if rc != 0:
            raise RuntimeError(f"the node exited with {rc}: " + "\n".join(self.node.stderr[-5:]))
        return self.node.stderr


def _cpu(pid: int) -> tuple[float, float] | None:
    try:
        import psutil
    except ImportError:
        return None
    t = psutil.Process(pid).cpu_times()
    return (t.user + t.system, time.monotonic())


def _stat(f: Any, a: np.ndarray) -> float:
    return float(f(a)) if a.size else float("nan")


def _verdict(fig: dict[str, Any]) -> dict[str, Any]:
    """Whether the run kept up: every event, nothing lost, the pace kept, no backlog."""
    fig["publisher_limited"] = bool(fig["achieved_hz"] < 0.9 * fig["rate_hz"])
    fig["sustained"] = bool(
        fig["complete"]
        and not fig["lost"]
        and not fig["publisher_limited"]
        and fig["latency_ms_tail_median"] <= MAX_TAIL_MS
    )
    return fig


def _cpu_percent(cpu: tuple[Any, Any]) -> float:
    a, b = cpu
    if a is None or b is None or b[1] <= a[1]:
        return float("nan")
    return 100.0 * (b[0] - a[0]) / (b[1] - a[1])


def _ladder(bench: _Bench, seconds: float, rates: tuple[float, ...]) -> list[dict[str, Any]]:
    out = []
    for rate in rates:
        fig = bench.run(rate, seconds)
        out.append(fig)
        _log(fig)
        if not fig["sustained"]:
            break
    return out


def _log(fig: dict[str, Any]) -> None:
    from benchmarks._common import log

    log(
        f"ros2: {fig['rate_hz']:.0f} Hz (achieved {fig['achieved_hz']:.0f}): events "
        f"{fig['events']}/{fig['events_expected']}, latency median "
        f"{fig['latency_ms_median']:.2f} ms, p99 {fig['latency_ms_p99']:.2f} ms, "
        f"node CPU {fig['node_cpu_percent']:.0f} %, lost {fig['lost']}, "
        f"sustained {fig['sustained']}"
    )


# ------------------------------------------------------------------------ run
def _node_argv(model: Path, domain: int, block: int) -> list[str]:
    return [
        sys.executable, "-m", "mtshapelets", "ros2", str(model), "--topic", TOPIC,
        "--domain", str(domain), "--events", EVENTS, "--rate", f"{MODEL_RATE:g}",
        "--block", str(block),
    ]  # fmt: skip


def _relay_argv(domain: int) -> list[str]:
    code = (
        f"import sys; sys.path.insert(0, {str(ROOT)!r}); "
        f"from benchmarks.bench_ros2 import relay_main; relay_main({domain}, {RELAY_EVERY})"
    )
    return [sys.executable, "-c", code]


def _measure(bench: _Bench, quick: bool, ladder: bool) -> dict[str, Any]:
    """Warm up, then the latency runs, then (``ladder``) the rates until one is not kept up."""
    lat_seconds = 2.0 if quick else 10.0
    try:
        bench.run(2000.0, 0.5)  # warm-up: kernels loaded, discovery done
        lat = []
        for rate in LATENCY_RATES:
            lat.append(bench.run(rate, lat_seconds))
            _log(lat[-1])
        steps = []
        if ladder:
            steps = _ladder(bench, 1.0 if quick else 4.0, LADDER[:2] if quick else LADDER)
        bench.close()
    finally:
        bench.node.kill()
    return {"latency": lat, "ladder": steps}


def run(quick: bool) -> dict[str, Any]:
    """Measure; return ``{"figures": {...}, "rows": [...], "title": ...}`` (run.py's format)."""
    from benchmarks._common import row
    from mtshapelets.ros2 import have_cyclonedds

    if not have_cyclonedds():
        return {
            "figures": {"status": "skipped"},
            "rows": [row("ros2", "node over DDS", "cyclonedds not installed", status="skipped")],
        }
    # this process only times arrivals: no collector pause, quick thread switches
    # (both put back afterwards: run.py goes on with other benchmarks)
    switch = sys.getswitchinterval()
    gc.collect()
    gc.freeze()
    sys.setswitchinterval(1e-4)
    try:
        return _run(quick)
    finally:
        sys.setswitchinterval(switch)
        gc.unfreeze()


def _run(quick: bool) -> dict[str, Any]:
    from benchmarks._common import log
    from mtshapelets.cli.cmd_ros2 import DEFAULT_BLOCK

    with tempfile.TemporaryDirectory(prefix="mts-bench-ros2-") as tmp:
        folder = Path(tmp)
        model, det, x = _model(folder, quick)
        np.save(folder / "signal.npy", x)
        fig: dict[str, Any] = {"model_rate_hz": MODEL_RATE, "classes": len(det.classes_)}

        def node_events(n: int) -> list[tuple[str, int, int]]:
            return _expected(det, x[:n])

        def relay_events(n: int) -> list[tuple[str, int, int]]:
            return [("relay", i, i) for i in range(RELAY_EVERY - 1, n, RELAY_EVERY)]

        log("ros2: the relay (DDS and the machine, no detector)")
        relay = _Bench(_relay_argv(DOMAIN), relay_events, folder, DOMAIN)
        fig["relay"] = _measure(relay, quick, ladder=not quick)
        for k, block in enumerate((DEFAULT_BLOCK,) if quick else (DEFAULT_BLOCK, 1)):
            log(f"ros2: the node, --block {block}")
            domain = DOMAIN + 1 + k
            bench = _Bench(_node_argv(model, domain, block), node_events, folder, domain)
            fig[f"block{block}"] = _measure(bench, quick, ladder=True)
    return {"title": "ROS 2 node over DDS", "figures": fig, "rows": _rows(fig)}


def _max_rate(steps: list[dict[str, Any]]) -> float:
    ok = [s["rate_hz"] for s in steps if s["sustained"]]
    return max(ok) if ok else 0.0


def _latency_rows(figs: list[dict[str, Any]], what: str, targets: bool) -> list[dict[str, str]]:
    from benchmarks._common import row

    rows = []
    for f in figs:
        r = f"{f['rate_hz'] / 1000:g} kHz"
        for key, what_stat, limit in (
            ("latency_ms_median", f"({f['events']} events): median", 2.0),
            ("latency_ms_p99", ": 99th percentile", 10.0),
        ):
            rows.append(
                row(
                    "ros2",
                    f"{what} at {r} input{' ' if what_stat[0] == '(' else ''}{what_stat}",
                    f"{f[key]:.2f} ms",
                    f"<= {limit:g} ms" if targets else "",
                    ok=f[key] <= limit if targets else None,
                )
            )
        if targets:
            rows.append(row("ros2", f"node CPU at {r} input", f"{f['node_cpu_percent']:.0f} %"))
    return rows


def _rate_row(steps: list[dict[str, Any]], what: str, target: bool) -> dict[str, str]:
    from benchmarks._common import row

    top = _max_rate(steps)
    why = ""
    if steps and not steps[-1]["sustained"]:
        s = steps[-1]
        if s["publisher_limited"]:
            why = f"; at {s['rate_hz']:,.0f} Hz the publisher managed {s['achieved_hz']:,.0f}"
        else:
            why = (
                f"; at {s['rate_hz']:,.0f} Hz: events {s['events']}/{s['events_expected']}, "
                f"latency at the end {s['latency_ms_tail_median']:.1f} ms"
            )
    elif steps:
        why = " (the highest tried)"
    return row(
        "ros2",
        f"highest input rate sustained, {what}{why}",
        f"{top:,.0f} Hz",
        ">= 2,000 Hz" if target else "",
        ok=top >= 2000.0 if target else None,
    )


def _rows(fig: dict[str, Any]) -> list[dict[str, str]]:
    from mtshapelets.cli.cmd_ros2 import DEFAULT_BLOCK

    main = fig[f"block{DEFAULT_BLOCK}"]
    rows = _latency_rows(main["latency"], "added latency, sample published -> event received", True)
    rows.append(
        _rate_row(
            main["ladder"], f"{fig['classes']}-class 3-D model, --block {DEFAULT_BLOCK}", True
        )
    )
    if "block1" in fig:
        rows.append(_rate_row(fig["block1"]["ladder"], "--block 1 (message by message)", False))
    rows += _latency_rows(fig["relay"]["latency"], "baseline: a bare DDS relay, no detector", False)
    if fig["relay"]["ladder"]:
        rows.append(_rate_row(fig["relay"]["ladder"], "baseline relay (the harness)", False))
    return rows


def main(argv: list[str] | None = None) -> int:
    from benchmarks._common import format_table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="the full ladder and both block modes")
    args = parser.parse_args(argv)
    result = run(quick=not args.full)
    print(format_table(result["rows"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
