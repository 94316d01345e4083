"""The ROS 2 messages the node reads and writes, as Cyclone DDS types.

``WrenchStamped`` (``geometry_msgs/msg/WrenchStamped``) and ``String``
(``std_msgs/msg/String``) with the nested ``Header``, ``Time``, ``Wrench``
and ``Vector3``, declared as :class:`cyclonedds.idl.IdlStruct` dataclasses
under the DDS type names ROS 2 uses (``geometry_msgs::msg::dds_::WrenchStamped_``)
and serialised as ROS 2 does: plain CDR (XCDR1), little-endian, behind the
4-byte encapsulation header.  ``tests/test_ros2_wire.py`` compares the
bytes with those of the ROS 2 serialiser of ``rosbags``, both ways.

The message classes exist only where ``cyclonedds`` is installed
(``pip install 'mtshapelets[ros2]'``); this module imports without it, and
asking for a class then raises an :class:`ImportError` that says so.
:func:`split_stamp` and :func:`stamp_seconds` need nothing.
"""

# no ``from __future__ import annotations``: cyclonedds reads the field types
# of the message classes at run time
import math
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtshapelets.ros2.names import STRING, WRENCH_STAMPED, dds_type

try:
    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl import types as _t
except ImportError:  # the ros2 extra is not installed: no message classes
    IdlStruct = None

__all__ = [
    "MESSAGE_CLASSES",
    "split_stamp",
    "split_stamp_ns",
    "stamp_seconds",
]

#: The message classes (defined where cyclonedds is installed).
MESSAGE_CLASSES = ("Time", "Header", "Vector3", "Wrench", "WrenchStamped", "String")

_NS = 1_000_000_000
#: the fixed parts of a WrenchStamped in plain little-endian CDR (after the
#: 4-byte encapsulation header): sec, nanosec, frame_id length; the wrench
_STAMP_LE = struct.Struct("<iII")
_WRENCH_LE = struct.Struct("<6d")


def split_stamp(t: float) -> tuple[int, int]:
    """Return ``(sec, nanosec)`` of a time in seconds, as a ROS 2 header stamp holds it.

    ``nanosec`` is always in ``0 .. 999999999``; times before 1970 have a
    negative ``sec``.

    Examples
    --------
    >>> split_stamp(1700000000.25)
    (1700000000, 250000000)
    >>> split_stamp(-0.5)
    (-1, 500000000)
    """
    if not math.isfinite(t):
        raise ValueError(f"a stamp must be a finite time in seconds, got {t!r}")
    sec = math.floor(t)
    ns = round((t - sec) * _NS)
    if ns >= _NS:  # rounded up to the next second
        sec, ns = sec + 1, ns - _NS
    return int(sec), int(ns)


def split_stamp_ns(ns: int) -> tuple[int, int]:
    """Return ``(sec, nanosec)`` of a time in integer nanoseconds (exact).

    Examples
    --------
    >>> split_stamp_ns(1_700_000_000_250_000_000), split_stamp_ns(-1)
    ((1700000000, 250000000), (-1, 999999999))
    """
    sec, nanosec = divmod(int(ns), _NS)
    return sec, nanosec


def stamp_seconds(sec: int, nanosec: int) -> float:
    """Return a header stamp ``(sec, nanosec)`` as seconds.

    Examples
    --------
    >>> stamp_seconds(1700000000, 250000000)
    1700000000.25
    """
    return sec + nanosec * 1e-9


if IdlStruct is not None:

    @dataclass
    class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
        """``builtin_interfaces/msg/Time``."""

        sec: _t.int32
        nanosec: _t.uint32

    @dataclass
    class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
        """``std_msgs/msg/Header``."""

        stamp: Time
        frame_id: str

    @dataclass
    class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
        """``geometry_msgs/msg/Vector3``."""

        x: _t.float64
        y: _t.float64
        z: _t.float64

    @dataclass
    class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
        """``geometry_msgs/msg/Wrench``."""

        force: Vector3
        torque: Vector3

    @dataclass
    class WrenchStamped(IdlStruct, typename=dds_type(WRENCH_STAMPED)):
        """``geometry_msgs/msg/WrenchStamped``.

        Examples
        --------
        >>> msg = WrenchStamped.of(1700000000.25, [1.0, 2.0, 3.0, 0.1, 0.2, 0.3], "ft")
        >>> msg.stamp(), msg.values()
        (1700000000.25, (1.0, 2.0, 3.0, 0.1, 0.2, 0.3))
        >>> WrenchStamped.of(1_700_000_000_000_000_001, [0.0] * 6).stamp_ns()
        1700000000000000001
        >>> msg.serialize()[:8].hex()
        '0001000000f15365'
        """

        header: Header
        wrench: Wrench

        @classmethod
        def deserialize(
            cls, data: bytes, has_header: bool = True, use_version_2: bool | None = None
        ) -> "WrenchStamped":
            """Decode CDR bytes; plain little-endian CDR (what ROS 2 sends) the fast way.

            The layout of that case is fixed but for the length of
            ``frame_id``; it is read with :mod:`struct` (about 2 µs against
            some 20 µs of cyclonedds' generic decoder, which does every other
            case).  Equal results: ``tests/test_ros2_wire.py``.
            """
            if has_header and use_version_2 is None and data[:2] == b"\x00\x01":
                try:
                    return cls._from_plain_cdr_le(data)
                except (struct.error, UnicodeDecodeError, ValueError):
                    pass  # malformed: the generic decoder says what is wrong
            return super().deserialize(data, has_header=has_header, use_version_2=use_version_2)

        @classmethod
        def _from_plain_cdr_le(cls, data: bytes) -> "WrenchStamped":
            sec, nanosec, n = _STAMP_LE.unpack_from(data, 4)
            if n < 1 or data[15 + n] != 0:
                raise ValueError("frame_id is not a NUL-terminated CDR string")
            end = 16 + n
            end += -(end - 4) % 8  # doubles align to 8 from the end of the header
            fx, fy, fz, tx, ty, tz = _WRENCH_LE.unpack_from(data, end)
            frame = bytes(data[16 : 15 + n]).decode("utf-8")
            return cls(
                Header(Time(sec, nanosec), frame),
                Wrench(Vector3(fx, fy, fz), Vector3(tx, ty, tz)),
            )

        @classmethod
        def of(cls, t: float | int, wrench: Any, frame_id: str = "") -> "WrenchStamped":
            """Return the message of ``fx fy fz tx ty tz`` stamped ``t``.

            ``t`` in seconds (a float), or in nanoseconds (an int: exact).
            """
            fx, fy, fz, tx, ty, tz = (float(v) for v in wrench)
            if isinstance(t, int | np.integer):
                sec, ns = split_stamp_ns(int(t))
            else:
                sec, ns = split_stamp(float(t))
            return cls(
                Header(Time(sec, ns), frame_id),
                Wrench(Vector3(fx, fy, fz), Vector3(tx, ty, tz)),
            )

        def stamp(self) -> float:
            """Return the header stamp in seconds."""
            s = self.header.stamp
            return stamp_seconds(s.sec, s.nanosec)

        def stamp_ns(self) -> int:
            """Return the header stamp in nanoseconds (exact)."""
            s = self.header.stamp
            return s.sec * _NS + s.nanosec

        def values(self) -> tuple[float, float, float, float, float, float]:
            """Return ``(fx, fy, fz, tx, ty, tz)``."""
            f, m = self.wrench.force, self.wrench.torque
            return (f.x, f.y, f.z, m.x, m.y, m.z)

    @dataclass
    class String(IdlStruct, typename=dds_type(STRING)):
        """``std_msgs/msg/String``.

        Examples
        --------
        >>> String('{"gap": true}').serialize().hex()
        '000100000e0000007b22676170223a20747275657d00'
        """

        data: str


def __getattr__(name: str) -> Any:
    if name in MESSAGE_CLASSES:
        raise ImportError(
            f"the ROS 2 message {name} needs the optional 'cyclonedds' package: "
            "pip install 'mtshapelets[ros2]'"
        )
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
