"""rosbag2 (ROS 2 Jazzy) compatible MCAP bags written, checked, recovered and read without ROS.

Messages are raw CDR bytes; nothing in this package imports rclpy. See :mod:`.writer` for the
layout and the crash-safety guarantees, :mod:`.msgdefs` for the schema rule, :mod:`.qos` for
the QoS serialization, :mod:`.check` for verification (:mod:`.scan` reads the file),
:mod:`.recover` for recovery and :mod:`.read` for reading; :mod:`.errors` holds the exceptions.
"""

from .check import BagReport, TopicReport, check_bag
from .errors import BagNotFoundError, BagUnfinishedError, BagWriteError, NotMcapError
from .msgdefs import MessageDefinitionError, message_definition, share_dirs, type_hash
from .qos import qos_profile_dict, serialize_qos_profiles
from .read import read_messages
from .recover import recover_bag
from .writer import BagWriter

__all__ = [
    "BagNotFoundError",
    "BagReport",
    "BagUnfinishedError",
    "BagWriteError",
    "BagWriter",
    "MessageDefinitionError",
    "NotMcapError",
    "TopicReport",
    "check_bag",
    "message_definition",
    "qos_profile_dict",
    "read_messages",
    "recover_bag",
    "serialize_qos_profiles",
    "share_dirs",
    "type_hash",
]
