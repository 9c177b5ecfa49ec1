"""What crosses from the grader's child process to the grader: one JSON object a line.

JSON, not pickle: the child runs the learner's code, and whatever it writes must stay
data when the grader reads it.  A value keeps what the verdict needs of it: numbers,
truth values, texts (cut to ``TEXT``), and tuples and lists told apart; anything else
becomes a ``Foreign`` that says in words what it was.  A frame travels as its bytes.
"""

from __future__ import annotations

import base64
import json
import math
from array import array

from ..render import CHANNELS, Frame
from .grading import Outcome
from .guard import Foreign, describe

TEXT = 200
"""The longest text sent as it is."""
ITEMS = 4096
"""The longest tuple or list sent item by item (a longer one is described)."""
DEPTH = 4


def value_to_wire(value, depth: int = 0):
    if value is None or isinstance(value, str):
        return value if value is None or len(value) <= TEXT else value[:TEXT]
    if isinstance(value, bool):
        return bool(value)
    if isinstance(value, int):
        return {"int": str(int(value))} if abs(value) > 2 ** 53 else int(value)
    if isinstance(value, float):
        x = float(value)
        return x if math.isfinite(x) else {"float": repr(x)}
    if isinstance(value, tuple | list) and len(value) <= ITEMS and depth < DEPTH:
        return {"tuple" if isinstance(value, tuple) else "list": [value_to_wire(v, depth + 1) for v in value]}
    return {"foreign": describe(value)}


def value_from_wire(data):
    if not isinstance(data, dict):
        return data
    if "tuple" in data:
        return tuple(value_from_wire(v) for v in data["tuple"])
    if "list" in data:
        return [value_from_wire(v) for v in data["list"]]
    if "int" in data:
        return int(data["int"])
    if "float" in data:
        return float(data["float"])
    return Foreign(str(data.get("foreign", "something the grader could not read")))


def outcome_to_wire(outcome: Outcome) -> dict:
    return {"returned": value_to_wire(outcome.returned), "compared": value_to_wire(outcome.compared),
            "failure": outcome.failure, "not_written": outcome.not_written, "more_output": outcome.more_output,
            "seconds": outcome.seconds}


def outcome_from_wire(data: dict, output: list[str]) -> Outcome:
    return Outcome(value_from_wire(data.get("returned")), value_from_wire(data.get("compared")),
                   str(data.get("failure") or ""), bool(data.get("not_written")), tuple(output),
                   int(data.get("more_output") or 0), float(data.get("seconds") or 0.0))


def frame_to_wire(frame: Frame) -> dict:
    coverage = frame.coverage
    return {"width": frame.width, "height": frame.height, "typecode": frame.data.typecode,
            "data": base64.b64encode(frame.data.tobytes()).decode(),
            "coverage": None if coverage is None else base64.b64encode(coverage.tobytes()).decode()}


def frame_from_wire(data: dict) -> Frame:
    typecode = "d" if data.get("typecode") == "d" else "f"
    pixels = array(typecode, base64.b64decode(data["data"]))
    coverage = None if data.get("coverage") is None else array(typecode, base64.b64decode(data["coverage"]))
    frame = Frame(int(data["width"]), int(data["height"]), pixels, coverage)
    if len(pixels) != frame.width * frame.height * len(CHANNELS):
        raise ValueError("the picture's size does not match its pixels")
    return frame


def dumps(message: dict) -> bytes:
    return (json.dumps(message, separators=(",", ":")) + "\n").encode()


def loads(line: bytes) -> dict:
    message = json.loads(line)
    if not isinstance(message, dict):
        raise ValueError("not a message")
    return message
