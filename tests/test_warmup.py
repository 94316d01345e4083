"""The warm-up and the canonical kernel inputs: one compilation per kernel, whatever the data."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import mtshapelets
from mtshapelets._bank import kernel_array
from mtshapelets._warmup import _check_data, _compile_log, kernel_signatures, warmup
from mtshapelets.cli.main import main
from mtshapelets.detector import ShapeletEventDetector

SRC = Path(__file__).resolve().parent.parent / "src"


def _read_only(a):
    a = np.array(a)
    a.setflags(write=False)
    return a


#: the layouts and dtypes users hand in, all of the same values
VARIANTS = {
    "float32": lambda s: s.astype(np.float32),
    "fortran": np.asfortranarray,
    "strided": lambda s: np.repeat(s, 2, axis=1)[:, ::2],
    "int": lambda s: np.round(s * 10).astype(np.int64),
    "read-only": _read_only,
}


def _signatures():
    return {name: set(map(str, d.signatures)) for name, d, _ in kernel_signatures()}


def _model(det):
    """The fitted model as a dict, less the wall time of the fit."""
    doc = det.to_dict()
    doc["training"] = {k: v for k, v in doc["training"].items() if not k.endswith("_seconds")}
    return doc


def _use(series, labels):
    det = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(series, labels)
    det.detect(series[0])
    det.transform(series[:2])
    stream = det.stream()
    stream.update(series[1][:20])  # a block in the caller's layout
    for row in series[1][20:24]:
        stream.update(row)
    stream.finish()
    mtshapelets.znorm(series[0][:, 0], 0.1)
    return det


def test_warmup_cli_exits_0_and_leaves_nothing_to_compile(capsys):
    assert main(["warmup", "-q"]) == 0
    out = capsys.readouterr().out
    assert f"{len(kernel_signatures())} kernels in" in out
    assert "still compiled: nothing" in out


def test_warmup_function_reports_every_kernel():
    report = mtshapelets.warmup(check=False)
    names = [k.name for k in report.kernels]
    assert names == [name for name, _, _ in kernel_signatures()]
    # already warm in this process: every kernel is there, none is compiled again
    assert report.count("loaded") + report.count("cached") == len(names)
    assert report.check_compiled == ()
    assert "kernels in" in report.summary()


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_odd_inputs_compile_no_second_specialisation(variant):
    warmup(check=False)
    before = _signatures()
    series, labels = _check_data(3, seed=5)
    with _compile_log() as compiled:
        _use([VARIANTS[variant](s) for s in series], labels)
    after = _signatures()
    assert compiled == []
    assert after == before
    for name, dispatcher, sig in kernel_signatures():
        args = tuple(getattr(sig, "args", sig))
        assert args in dispatcher.overloads, name
        if len(before[name]) <= 1:
            assert len(dispatcher.signatures) == 1, (name, after[name])


def test_six_dimensions_use_the_same_kernels():
    warmup(check=False)
    before = _signatures()
    series, labels = _check_data(6, seed=2)
    with _compile_log() as compiled:
        _use(series, labels)
    assert compiled == []
    assert _signatures() == before


def test_float32_input_gives_the_model_of_its_float64_values():
    series, labels = _check_data(3, seed=7)
    s32 = [s.astype(np.float32) for s in series]
    a = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(s32, labels)
    b = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(
        [s.astype(np.float64) for s in s32], labels
    )
    assert _model(a) == _model(b)
    assert a.detect(s32[0]) == b.detect(s32[0].astype(np.float64))
    # Fortran order and a strided view of float64 data: the very same model
    c = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(
        [np.asfortranarray(s) for s in series], labels
    )
    d = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(series, labels)
    assert _model(c) == _model(d)


def test_stream_of_fortran_blocks_equals_c_blocks():
    series, labels = _check_data(3, seed=3)
    det = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(series, labels)
    x = series[0]
    a, b = det.stream(), det.stream()
    got_c = a.update(x[:30]) + a.update(x[30:]) + a.finish()
    xf = np.asfortranarray(x)
    got_f = b.update(xf[:30]) + b.update(xf[30:]) + b.finish()
    assert got_c == got_f


def test_kernel_array_copies_only_when_needed():
    c = np.zeros((3, 2))
    assert kernel_array(c) is c
    ro = _read_only(c)
    out = kernel_array(ro)
    assert out is not ro and out.flags.writeable and np.array_equal(out, ro)
    f = kernel_array(np.asfortranarray(np.ones((3, 2), dtype=np.int32)))
    assert f.dtype == np.float64 and f.flags.c_contiguous
    assert kernel_array([1, 0], bool).dtype == np.bool_


def test_a_fresh_process_after_warmup_compiles_nothing():
    """The cache written by warmup() serves a new process, on data of another shape."""
    warmup(check=False)
    code = textwrap.dedent(
        """
        import numpy as np
        from mtshapelets._warmup import _check_data, _compile_log, _exercise
        with _compile_log() as compiled:
            _exercise(6)
            series, labels = _check_data(3, seed=1)
            from mtshapelets.detector import ShapeletEventDetector
            det = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3)
            det.fit([np.asfortranarray(s.astype(np.float32)) for s in series], labels)
        print("compiled:", compiled)
        """
    )
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    env.pop("NUMBA_DISABLE_JIT", None)
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600
    )
    assert res.returncode == 0, res.stderr
    assert "compiled: []" in res.stdout, res.stdout
