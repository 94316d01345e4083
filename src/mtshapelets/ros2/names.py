"""ROS 2 names on DDS: topics, types, the domain id, and a loopback configuration.

ROS 2 maps a topic ``/wrench`` to the DDS topic ``rt/wrench`` and a message
type ``geometry_msgs/msg/WrenchStamped`` to the DDS type
``geometry_msgs::msg::dds_::WrenchStamped_``; nodes of one ``ROS_DOMAIN_ID``
see each other.  Nothing here needs Cyclone DDS.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping

__all__ = [
    "MAX_DOMAIN_ID",
    "STRING",
    "WRENCH_STAMPED",
    "dds_topic",
    "dds_type",
    "domain_id",
    "have_cyclonedds",
    "loopback_config",
    "ros_type",
]

#: The ROS 2 message types the node reads and writes.
WRENCH_STAMPED = "geometry_msgs/msg/WrenchStamped"
STRING = "std_msgs/msg/String"

#: The largest domain id Cyclone DDS accepts with its default port mapping.
MAX_DOMAIN_ID = 232

#: A ROS 2 topic name: tokens of letters, digits and ``_`` (never two in a row),
#: separated by ``/``, none starting with a digit (ROS 2's topic name rules).
_TOPIC = re.compile(r"/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*")


def dds_topic(name: str) -> str:
    """Return the DDS topic of the ROS 2 topic ``name`` (``/wrench`` -> ``rt/wrench``).

    A relative name (``wrench``) is taken in the root namespace, as a node
    without a namespace resolves it.

    Raises
    ------
    ValueError
        If ``name`` is not a ROS 2 topic name; the message says why.

    Examples
    --------
    >>> dds_topic("/wrench"), dds_topic("ft_sensor/wrench")
    ('rt/wrench', 'rt/ft_sensor/wrench')
    >>> dds_topic("/9lives")
    Traceback (most recent call last):
    ...
    ValueError: '/9lives' is not a ROS 2 topic name: tokens of letters, digits and single _ separated by /, none starting with a digit
    """  # noqa: E501
    if not isinstance(name, str) or _TOPIC.fullmatch(name) is None or "__" in name:
        raise ValueError(
            f"{name!r} is not a ROS 2 topic name: tokens of letters, digits and single _ "
            "separated by /, none starting with a digit"
        )
    return "rt/" + name.lstrip("/")


def dds_type(ros: str) -> str:
    """Return the DDS type name of a ROS 2 message type.

    Examples
    --------
    >>> dds_type("geometry_msgs/msg/WrenchStamped")
    'geometry_msgs::msg::dds_::WrenchStamped_'
    """
    package, kind, name = ros.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def ros_type(dds: str) -> str:
    """Return the ROS 2 message type of a DDS type name (the name itself if not ROS 2's).

    Examples
    --------
    >>> ros_type("std_msgs::msg::dds_::String_")
    'std_msgs/msg/String'
    >>> ros_type("HelloWorldData::Msg")
    'HelloWorldData::Msg'
    """
    m = re.fullmatch(r"(\w+)::(msg|srv|action)::dds_::(\w+)_", dds)
    return dds if m is None else f"{m[1]}/{m[2]}/{m[3]}"


def domain_id(value: int | None = None, environ: Mapping[str, str] | None = None) -> int:
    """Return the DDS domain: ``value``, else ``ROS_DOMAIN_ID``, else 0 (ROS 2's default).

    Raises
    ------
    ValueError
        If the id (given or from the environment) is not a whole number in
        ``0 .. MAX_DOMAIN_ID``.

    Examples
    --------
    >>> domain_id(None, {"ROS_DOMAIN_ID": "42"}), domain_id(7, {"ROS_DOMAIN_ID": "42"})
    (42, 7)
    >>> domain_id(None, {})
    0
    >>> domain_id(None, {"ROS_DOMAIN_ID": "lab"})
    Traceback (most recent call last):
    ...
    ValueError: ROS_DOMAIN_ID='lab' is not a domain id: a whole number from 0 to 232
    """
    env = os.environ if environ is None else environ
    if value is not None:
        text, where = str(value), "--domain"
    else:
        text, where = env.get("ROS_DOMAIN_ID", "").strip(), "ROS_DOMAIN_ID"
        if not text:
            return 0
    if not re.fullmatch(r"\d+", text) or int(text) > MAX_DOMAIN_ID:
        raise ValueError(
            f"{where}={text!r} is not a domain id: a whole number from 0 to {MAX_DOMAIN_ID}"
        )
    return int(text)


def have_cyclonedds() -> bool:
    """Return whether the optional ``cyclonedds`` package (``mtshapelets[ros2]``) is there.

    Examples
    --------
    >>> isinstance(have_cyclonedds(), bool)
    True
    """
    import importlib.util

    return importlib.util.find_spec("cyclonedds") is not None


def loopback_config(max_participants: int = 20) -> str:
    """Return a Cyclone DDS configuration that stays on this machine (``CYCLONEDDS_URI``).

    Bound to 127.0.0.1 with multicast off: participants find each other by
    unicast to the ports of the first ``max_participants`` participant
    indices on 127.0.0.1.  Give it to Cyclone as the value of
    ``CYCLONEDDS_URI`` (the XML itself, or ``file://`` and a file holding it).

    Examples
    --------
    >>> xml = loopback_config()
    >>> "<AllowMulticast>false</AllowMulticast>" in xml, '<Peer address="127.0.0.1"/>' in xml
    (True, True)
    """
    n = int(max_participants)
    if not 1 <= n <= 120:
        raise ValueError(f"max_participants must be from 1 to 120, got {max_participants!r}")
    return (
        '<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">'
        "<General><Interfaces>"
        '<NetworkInterface address="127.0.0.1"/>'
        "</Interfaces><AllowMulticast>false</AllowMulticast></General>"
        "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
        f"<MaxAutoParticipantIndex>{n - 1}</MaxAutoParticipantIndex>"
        '<Peers><Peer address="127.0.0.1"/></Peers></Discovery>'
        "</Domain></CycloneDDS>"
    )
