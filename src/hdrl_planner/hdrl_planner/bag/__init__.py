"""Recording and reading rosbag2 bags (MCAP storage, metadata version 9) with ``rosbags``.

- :mod:`.recorder`  -- the recorder node (``python -m hdrl_planner.bag.recorder``, ``hdrl bag record``)
- :mod:`.reader`    -- open a run/bag directory, iterate decoded messages of a topic
- :mod:`.info`      -- ``hdrl bag info`` (topics, types, counts, duration)
- :mod:`.replay`    -- ``hdrl bag replay``: republish raw messages paced by their timestamps
- :mod:`.qos`       -- QoS conversions between rclpy and rosbags

A *run directory* is ``runs/<timestamp>/`` as written by ``hdrl bringup``: ``bag/`` (the rosbag2
directory), ``logs/<node>.log``, ``ros_log/``.  Every function taking a ``path`` accepts either.
Nothing here imports rclpy at import time except the recorder and replay entry points.
"""
