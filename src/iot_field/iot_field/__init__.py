"""ROS-free IoT field core: nodes and data (eq. 8), channel and jammers (eqs. 1-5), optimal split."""

from .bandwidth import optimal_split, slot_data_mb
from .channel import (ChannelModel, ChannelParams, SlotChannel, beam_radius_m, gain_from_loss_db, is_los,
                      jammer_gain, los_table, path_loss_db, rate_bps, sinr)
from .field import FieldParams, IoTFieldSim, JammerDraw, SlotOutcome, collected_mb

__all__ = [
    "ChannelModel", "ChannelParams", "FieldParams", "IoTFieldSim", "JammerDraw", "SlotChannel", "SlotOutcome",
    "beam_radius_m", "collected_mb", "gain_from_loss_db", "is_los", "jammer_gain", "los_table",
    "optimal_split", "path_loss_db", "rate_bps", "sinr", "slot_data_mb",
]
