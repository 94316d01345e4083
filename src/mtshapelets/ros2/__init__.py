"""ROS 2 without ROS: contact events live from a ``WrenchStamped`` topic over DDS.

ROS 2 talks DDS; this package talks to it directly through Cyclone DDS
(``pip install 'mtshapelets[ros2]'``), one of the DDS implementations ROS 2
ships as its middleware, so no ROS installation is needed:

* :mod:`mtshapelets.ros2.names` -- topic and type names, the domain id, a
  loopback configuration (nothing here needs Cyclone DDS);
* :mod:`mtshapelets.ros2.messages` -- ``WrenchStamped`` and ``String`` as
  DDS types, byte-identical to ROS 2's CDR;
* :mod:`mtshapelets.ros2.dds` -- the readers and writers with the QoS the
  node uses;
* :mod:`mtshapelets.ros2.player` -- publishing recordings as a sensor would.

The commands ``mtshapelets ros2`` (the node) and ``mtshapelets ros2-play``
are built on these.  Only the modules that talk DDS import ``cyclonedds``,
and only when they are imported; ``import mtshapelets`` never does.
"""

from __future__ import annotations

from mtshapelets.ros2.names import dds_topic, domain_id, have_cyclonedds, loopback_config

__all__ = ["dds_topic", "domain_id", "have_cyclonedds", "loopback_config"]
