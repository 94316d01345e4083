"""Progress: a live bar on a terminal, plain lines on a pipe, nothing with -q."""

import fcntl
import io
import os
import pty
import struct
import subprocess
import sys
import termios
import threading

import pytest

import mtshapelets as mts
from mtshapelets.cli._progress import ProgressDisplay


@pytest.fixture(scope="module")
def data_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("progress") / "wiping.csv"
    mts.save_db_csv(mts.simulate_wiping(n_episodes=40, seed=1), path)
    return path


FIT_ARGS = ["--sl-max", "20", "--n-lengths", "1", "--w-ext", "10"]


def _fit_on_a_terminal(data_csv, out):
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    chunks: list[bytes] = []

    def drain():
        while True:
            try:
                got = os.read(master, 4096)
            except OSError:  # the terminal closed
                return
            if not got:
                return
            chunks.append(got)

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    proc = subprocess.run(
        [sys.executable, "-m", "mtshapelets", "fit", str(data_csv), "-o", str(out), *FIT_ARGS],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=slave,
        timeout=300,
        env={**os.environ, "COLUMNS": "120"},
    )
    os.close(slave)
    reader.join(timeout=10)
    os.close(master)
    return proc, b"".join(chunks).decode("utf-8", "replace")


def _fit_on_a_pipe(data_csv, out, *extra):
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "mtshapelets",
            "fit",
            str(data_csv),
            "-o",
            str(out),
            *FIT_ARGS,
            *extra,
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_fit_shows_a_bar_on_a_terminal_and_plain_lines_on_a_pipe(data_csv, tmp_path):
    proc, tty_err = _fit_on_a_terminal(data_csv, tmp_path / "a.json")
    assert proc.returncode == 0, tty_err
    # tqdm redraws its bar in place: a carriage return not followed by a newline
    assert "%|" in tty_err and any(part and part[0] != "\n" for part in tty_err.split("\r")[1:])
    assert "step" in tty_err

    piped = _fit_on_a_pipe(data_csv, tmp_path / "b.json")
    assert piped.returncode == 0, piped.stderr
    assert "\r" not in piped.stderr and "%|" not in piped.stderr
    steps = [ln for ln in piped.stderr.splitlines() if "] step " in ln]
    assert steps and all(ln.startswith("[") for ln in steps)

    quiet = _fit_on_a_pipe(data_csv, tmp_path / "c.json", "-q")
    assert quiet.returncode == 0
    assert "step" not in quiet.stderr


def test_counted_lines_move_one_bar_per_name_and_others_print_above():
    out = io.StringIO()
    with ProgressDisplay("x: ", stream=out, bars=True) as progress:
        progress("fold 1/3: fit 0.1 s")
        progress("fold 2/3: fit 0.1 s")
        progress("a plain line")
        progress("step 5/7: dims (0,)")
        assert set(progress._bars) == {"fold", "step"}
        assert progress._bars["fold"].n == 2 and progress._bars["fold"].total == 3
    text = out.getvalue()
    assert "x: a plain line" in text and "\r" in text


def test_quiet_display_prints_nothing_and_gives_no_callback():
    out = io.StringIO()
    with ProgressDisplay(quiet=True, stream=out, bars=True) as progress:
        assert progress.callback is None
        progress("fold 1/2")
    assert out.getvalue() == ""
