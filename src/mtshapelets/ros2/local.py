"""Run ``mtshapelets ros2`` and ``ros2-play`` as processes on this machine only.

For trying the node without a robot, for the tests and the benchmark: every
process started here gets :func:`loopback_env` (Cyclone DDS bound to
127.0.0.1, multicast off), so nothing leaves the machine and two sessions on
different domain ids never meet.  :class:`Process` collects what a child
writes on stdout and stderr as it comes, waits for a line, and stops the
child -- with a signal, and by killing it if it does not end in time.
Nothing here imports Cyclone DDS.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from typing import IO

from mtshapelets.ros2.names import loopback_config

__all__ = ["Process", "loopback_env", "start_node", "start_player"]


def loopback_env(base: Mapping[str, str] | None = None, **extra: str) -> dict[str, str]:
    """Return an environment whose Cyclone DDS stays on the loopback interface.

    ``base`` (default: this process's environment) with ``CYCLONEDDS_URI``
    set to :func:`mtshapelets.ros2.names.loopback_config` and
    ``ROS_DOMAIN_ID`` removed (pass ``--domain``), plus ``extra``.

    Examples
    --------
    >>> env = loopback_env({"ROS_DOMAIN_ID": "5", "HOME": "/root"})
    >>> sorted(env), "127.0.0.1" in env["CYCLONEDDS_URI"]
    (['CYCLONEDDS_URI', 'HOME'], True)
    """
    env = dict(os.environ if base is None else base)
    env.pop("ROS_DOMAIN_ID", None)
    env["CYCLONEDDS_URI"] = loopback_config()
    env.update(extra)
    return env


class Process:
    """A child process whose stdout and stderr lines are collected as they come.

    Parameters
    ----------
    argv : sequence of str
        The command.
    env : mapping, optional
        Its environment (default: :func:`loopback_env`).

    Examples
    --------
    >>> import sys
    >>> with Process([sys.executable, "-c", "print('ready', flush=True)"]) as p:
    ...     p.wait_for("ready", timeout=30)
    ...     rc = p.wait(timeout=30)
    'ready'
    >>> rc
    0
    """

    def __init__(self, argv: Sequence[str], env: Mapping[str, str] | None = None) -> None:
        self.argv = list(argv)
        self.stdout: list[str] = []
        self.stderr: list[str] = []
        self._changed = threading.Condition()
        self._proc = subprocess.Popen(
            self.argv,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            encoding="utf-8",
            env=dict(loopback_env() if env is None else env),
        )
        self._readers = [
            threading.Thread(target=self._read, args=(pipe, lines), daemon=True)
            for pipe, lines in ((self._proc.stdout, self.stdout), (self._proc.stderr, self.stderr))
        ]
        for t in self._readers:
            t.start()

    def _read(self, pipe: IO[str], lines: list[str]) -> None:
        for line in pipe:
            with self._changed:
                lines.append(line.rstrip("\n"))
                self._changed.notify_all()
        with self._changed:
            self._changed.notify_all()

    @property
    def pid(self) -> int:
        """The child's process id."""
        return self._proc.pid

    @property
    def returncode(self) -> int | None:
        """The exit status, ``None`` while it runs."""
        return self._proc.poll()

    def wait_for(self, pattern: str, timeout: float, stream: str = "both") -> str:
        """Return the first line (stdout or stderr) matching the regex ``pattern``.

        Raises
        ------
        TimeoutError
            If no such line came within ``timeout`` seconds (or the child
            ended without one); the message holds the child's stderr.
        """
        rx = re.compile(pattern)
        end = time.monotonic() + timeout
        with self._changed:
            while True:
                pools = {"stdout": [self.stdout], "stderr": [self.stderr]}
                for lines in pools.get(stream, [self.stdout, self.stderr]):
                    for line in lines:
                        if rx.search(line):
                            return line
                left = end - time.monotonic()
                if left <= 0 or (self._proc.poll() is not None and not self._alive_readers()):
                    tail = "\n".join(self.stderr[-20:])
                    raise TimeoutError(
                        f"no line matching {pattern!r} from {self.argv[:3]} in {timeout:g} s; "
                        f"stderr:\n{tail}"
                    )
                self._changed.wait(min(left, 0.1))

    def _alive_readers(self) -> bool:
        return any(t.is_alive() for t in self._readers)

    def wait(self, timeout: float) -> int:
        """Wait for the child to end (killing it after ``timeout`` s); return its status."""
        try:
            rc = self._proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise
        for t in self._readers:
            t.join(timeout=5)
        return rc

    def stop(self, sig: int = signal.SIGINT, timeout: float = 20.0) -> int:
        """Send ``sig``; wait for the end (killing the child after ``timeout`` s)."""
        if self._proc.poll() is None:
            self._proc.send_signal(sig)
        return self.wait(timeout)

    def kill(self) -> None:
        """Kill the child if it still runs (and wait for it)."""
        if self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait(timeout=10)

    def __enter__(self) -> Process:
        return self

    def __exit__(self, *exc: object) -> None:
        self.kill()


def _command(
    command: str, first: str, topic: str, domain: int | None, extra: Sequence[str]
) -> list[str]:
    """``python -m mtshapelets COMMAND FIRST --topic T [--domain N] EXTRA...``."""
    args = [command, str(first), "--topic", topic]
    if domain is not None:  # else the child's ROS_DOMAIN_ID, else 0
        args += ["--domain", str(domain)]
    return [sys.executable, "-m", "mtshapelets", *args, *extra]


def start_node(
    model: str | os.PathLike[str],
    topic: str,
    domain: int | None,
    *extra: str,
    env: Mapping[str, str] | None = None,
) -> Process:
    """Start ``mtshapelets ros2 MODEL --topic T --domain N [extra]``; wait until it listens.

    The node is ready when its first stderr line (the topics and the model)
    is out: its subscription exists.  ``extra`` are further arguments
    (``--events``, ``--max-gap``, ...).  ``domain=None`` leaves ``--domain``
    out (the node takes ``ROS_DOMAIN_ID`` from ``env``, else 0).
    """
    p = Process(_command("ros2", str(model), topic, domain, extra), env)
    try:
        p.wait_for(r"^mtshapelets ros2: .* -> ", timeout=120, stream="stderr")
    except BaseException:
        p.kill()
        raise
    return p


def start_player(
    data: str | os.PathLike[str],
    topic: str,
    domain: int | None,
    *extra: str,
    env: Mapping[str, str] | None = None,
) -> Process:
    """Start ``mtshapelets ros2-play DATA --topic T --domain N [extra]``."""
    return Process(_command("ros2-play", str(data), topic, domain, extra), env)
