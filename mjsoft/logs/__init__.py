"""MCAP logs: one writer, one recorder of simulation streams, one reader."""

from mjsoft.logs.reader import LogReader
from mjsoft.logs.recorder import Recorder, TOPICS
from mjsoft.logs.writer import LOG_FORMAT, LogWriter, default_log_path

__all__ = ["LOG_FORMAT", "LogReader", "LogWriter", "Recorder", "TOPICS", "default_log_path"]
