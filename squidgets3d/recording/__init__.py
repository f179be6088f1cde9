"""Recordings of input events: format v1, JSON Lines (see docs/recording-format.md)."""

from squidgets3d.recording._model import FORMAT_NAME as FORMAT_NAME
from squidgets3d.recording._model import FORMAT_VERSION as FORMAT_VERSION
from squidgets3d.recording._model import Recording as Recording
from squidgets3d.recording._model import RecordingHeader as RecordingHeader
from squidgets3d.recording._reader import RecordingStream as RecordingStream
from squidgets3d.recording._reader import iter_recording as iter_recording
from squidgets3d.recording._reader import read_recording as read_recording
from squidgets3d.recording._writer import RecordingWriter as RecordingWriter
from squidgets3d.recording._writer import write_recording as write_recording
