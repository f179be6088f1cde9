"""Recordings of input events: format v1, JSON Lines (see docs/recording-format.md)."""

from vr.recording._model import FORMAT_NAME as FORMAT_NAME
from vr.recording._model import FORMAT_VERSION as FORMAT_VERSION
from vr.recording._model import Recording as Recording
from vr.recording._model import RecordingHeader as RecordingHeader
from vr.recording._reader import RecordingStream as RecordingStream
from vr.recording._reader import iter_recording as iter_recording
from vr.recording._reader import read_recording as read_recording
from vr.recording._writer import RecordingWriter as RecordingWriter
from vr.recording._writer import write_recording as write_recording
