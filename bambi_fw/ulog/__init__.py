"""ULog (PX4's log format) writing: :class:`ULogWriter` and the topics the SITL logs."""

from bambi_fw.ulog.topics import SITL_TOPICS
from bambi_fw.ulog.writer import Field, Topic, ULogWriter

__all__ = ["Field", "SITL_TOPICS", "Topic", "ULogWriter"]
