"""MCAP logs: one writer, one recorder of simulation streams, one reader; re-simulation in mjsoft.logs.resim."""

from mjsoft.logs.reader import Inputs, Keyframe, LogError, LogReader, States, read_spec
from mjsoft.logs.recorder import DISPLAY_RATE, TOPICS, Recorder
from mjsoft.logs.writer import LOG_FORMAT, LogWriter, default_log_path

__all__ = ["DISPLAY_RATE", "LOG_FORMAT", "Inputs", "Keyframe", "LogError", "LogReader", "LogWriter", "Recorder",
           "States", "TOPICS", "default_log_path", "read_spec"]
