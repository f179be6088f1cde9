"""Strict JSON for the project's file formats: re-exported from `scenes.strict_json`.

The implementation lives in the lowest package (`scenes`) so that scene definitions are read
through the same path as recordings, sessions and `match` inputs.
"""

from __future__ import annotations

from scenes.strict_json import MAX_DEPTH as MAX_DEPTH
from scenes.strict_json import MAX_INT as MAX_INT
from scenes.strict_json import CannotRead as CannotRead
from scenes.strict_json import ConstantRefused as ConstantRefused
from scenes.strict_json import DuplicateKey as DuplicateKey
from scenes.strict_json import InvalidJSON as InvalidJSON
from scenes.strict_json import LoneSurrogate as LoneSurrogate
from scenes.strict_json import NestedTooDeep as NestedTooDeep
from scenes.strict_json import NotUTF8 as NotUTF8
from scenes.strict_json import StrictJSONError as StrictJSONError
from scenes.strict_json import decode_utf8 as decode_utf8
from scenes.strict_json import describe as describe
from scenes.strict_json import freeze as freeze
from scenes.strict_json import join as join
from scenes.strict_json import loads as loads
from scenes.strict_json import read_file as read_file
from scenes.strict_json import show as show
from scenes.strict_json import thaw as thaw
