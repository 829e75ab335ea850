"""QoS conversions: rclpy ``QoSProfile`` <-> rosbags ``Qos`` (the bag's offered_qos_profiles).

The enum numbering of both libraries is the rmw one, but we convert by name to be safe.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)

INFINITE_NS = 2**63 - 1


def _qos_time(duration: Any) -> QosTime:
    ns = int(getattr(duration, "nanoseconds", duration))
    sec, nsec = divmod(ns, 1_000_000_000)
    return QosTime(sec, nsec)


def _enum_by_name(enum_cls, value, default):
    name = getattr(value, "name", str(value)).upper()
    return enum_cls.__members__.get(name, default)


def rclpy_to_rosbags(profile) -> Qos:
    """An rclpy QoSProfile (e.g. from ``get_publishers_info_by_topic``) as a rosbags Qos."""
    return Qos(
        history=_enum_by_name(QosHistory, profile.history, QosHistory.UNKNOWN),
        depth=int(profile.depth),
        reliability=_enum_by_name(QosReliability, profile.reliability, QosReliability.UNKNOWN),
        durability=_enum_by_name(QosDurability, profile.durability, QosDurability.UNKNOWN),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=_enum_by_name(QosLiveliness, profile.liveliness, QosLiveliness.UNKNOWN),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def is_transient_local(profiles: Sequence[Any]) -> bool:
    """True when every offered profile is transient_local (a latched topic)."""
    return bool(profiles) and all(
        getattr(p.durability, "name", str(p.durability)).upper() == "TRANSIENT_LOCAL" for p in profiles)


def is_best_effort(profiles: Sequence[Any]) -> bool:
    """True when some offered profile is best_effort (a reliable reader would not match it)."""
    return any(getattr(p.reliability, "name", str(p.reliability)).upper() == "BEST_EFFORT" for p in profiles)


def subscription_qos(offered: Sequence[Any], depth: int = 1000):
    """The rclpy QoS a recorder uses against these publishers (rosbag2's adaptive rule):
    transient_local only if all publishers are, best_effort if any publisher is."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if is_best_effort(offered) else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if is_transient_local(offered) else DurabilityPolicy.VOLATILE,
    )


def publisher_qos(offered: Sequence[Qos], depth: int = 10):
    """The rclpy QoS a replayer offers for a recorded topic (durability/reliability as recorded;
    the DDS-reported depth is 0, so keep_last ``depth``)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(depth, *(q.depth for q in offered)) if offered else depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if is_best_effort(offered) else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if is_transient_local(offered) else DurabilityPolicy.VOLATILE,
    )
