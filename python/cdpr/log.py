"""Run logs as MCAP files (Foxglove opens them): one JSON message per step and channel, each channel
with its JSON schema, and the run's settings as metadata.

Channels (``time`` is the step's time in seconds from the run's start; arrays are per cable or per
pose coordinate; a value that was not measured is ``null``, read back as NaN):

======================  ==============================================================================
``/cdpr/measurement``   ``angles``, ``rates``, ``tensions``: what the machine read
``/cdpr/reference``     ``pose``, ``velocity``, ``acceleration``: what the controller tracked
``/cdpr/estimate``      ``pose``: the controller's estimate (when it exposes one)
``/cdpr/truth``         ``pose``: the platform's true pose (when the machine knows it: a simulation)
``/cdpr/command``       ``values``, ``feedforward``, ``tensions`` and the flags ``feasible``, ``saturated``,
                        ``fk_converged``, ``safe_stop``
``/cdpr/timing``        ``wake_error`` (s late against the deadline), ``compute`` (s), ``controller`` (s),
                        ``overrun``
``/cdpr/events``        ``kind`` and ``message``: start, stop, safe stop, faults
======================  ==============================================================================

:func:`read` gives the channels back as NumPy arrays; ``cdpr log summary`` and ``cdpr log plot``
show a run.
"""

from __future__ import annotations

import json
import math
import os
import time as _time
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInputError

__all__ = ["write", "read", "RunLog", "CHANNELS", "summary"]

_NUM = {"type": ["number", "null"]}
_ARR = {"type": "array", "items": _NUM}
_TIME = {"type": "number", "description": "seconds from the start of the run"}


def _schema(title: str, **fields) -> dict:
    return {"title": title, "type": "object", "properties": {"time": _TIME, **fields},
            "required": ["time", *fields]}


#: Topic → (schema, fields as (record key, index) pairs).
CHANNELS = {
    "/cdpr/measurement": _schema("cdpr.Measurement", angles=_ARR, rates=_ARR, tensions=_ARR),
    "/cdpr/reference": _schema("cdpr.Reference", pose=_ARR, velocity=_ARR, acceleration=_ARR),
    "/cdpr/estimate": _schema("cdpr.Estimate", pose=_ARR),
    "/cdpr/truth": _schema("cdpr.Truth", pose=_ARR),
    "/cdpr/command": _schema(
        "cdpr.Command", values=_ARR, feedforward=_ARR, tensions=_ARR, feasible={"type": "boolean"},
        saturated={"type": "boolean"}, fk_converged={"type": "boolean"}, safe_stop={"type": "boolean"},
    ),
    "/cdpr/timing": _schema("cdpr.Timing", wake_error=_NUM, compute=_NUM, controller=_NUM,
                            overrun={"type": "boolean"}),
    "/cdpr/events": _schema("cdpr.Event", kind={"type": "string"}, message={"type": "string"}),
}

_FLAGS = ("feasible", "saturated", "fk_converged", "safe_stop")


def _list(a) -> list:
    return [None if not math.isfinite(x) else x for x in a.tolist()]


def _rows(record: dict):
    """(topic, time, payload) for every message of a runner's record, in time order."""
    time = record["time"]
    for i, t in enumerate(time.tolist()):
        yield "/cdpr/measurement", t, {"time": t, "angles": _list(record["angles"][i]),
                                       "rates": _list(record["rates"][i]),
                                       "tensions": _list(record["tensions_measured"][i])}
        ref = record["reference"][i]
        yield "/cdpr/reference", t, {"time": t, "pose": _list(ref[0]), "velocity": _list(ref[1]),
                                     "acceleration": _list(ref[2])}
        if np.isfinite(record["estimate"][i]).all():
            yield "/cdpr/estimate", t, {"time": t, "pose": _list(record["estimate"][i])}
        if np.isfinite(record["truth"][i]).all():
            yield "/cdpr/truth", t, {"time": t, "pose": _list(record["truth"][i])}
        cmd = record["command"][i]
        flags = record["flags"][i].tolist()
        yield "/cdpr/command", t, {"time": t, "values": _list(cmd[0]), "feedforward": _list(cmd[1]),
                                   "tensions": _list(cmd[2]), **dict(zip(_FLAGS, flags))}
        yield "/cdpr/timing", t, {"time": t, **{k: _list(record[k][i : i + 1])[0]
                                                for k in ("wake_error", "compute", "controller")},
                                  "overrun": bool(record["overrun"][i])}


def write(path: str | os.PathLike, record: dict, metadata: dict[str, str] | None = None) -> None:
    """Writes a runner's record (``LoopRunner.record``) to an MCAP file."""
    from mcap.writer import Writer

    start_ns = _time.time_ns()
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library="cdpr")
        channel_ids = {}
        for topic, schema in CHANNELS.items():
            schema_id = writer.register_schema(name=schema["title"], encoding="jsonschema",
                                               data=json.dumps(schema).encode())
            channel_ids[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_id)
        messages = list(_rows(record))
        messages += [("/cdpr/events", t, {"time": t, "kind": kind, "message": message})
                     for t, kind, message in record["events"]]
        messages.sort(key=lambda m: m[1])  # stable: each step's channels keep their order
        for sequence, (topic, t, payload) in enumerate(messages):
            stamp = start_ns + int(round(t * 1e9))
            writer.add_message(channel_id=channel_ids[topic], log_time=stamp, publish_time=stamp,
                               sequence=sequence, data=json.dumps(payload, allow_nan=False).encode())
        writer.add_metadata("cdpr", {k: str(v) for k, v in (metadata or {}).items()})
        writer.finish()


@dataclass(frozen=True)
class RunLog:
    """A run's log: ``channels[topic][field]`` is a NumPy array with one row per message (NaN
    where the value was null), ``events`` the (time, kind, message) list, ``metadata`` the run's
    settings."""

    channels: dict
    events: list
    metadata: dict

    def __getitem__(self, topic: str) -> dict:
        return self.channels[topic]


def read(path: str | os.PathLike) -> RunLog:
    """Reads a log written by a run (or any MCAP whose channels are JSON with these schemas)."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    columns: dict[str, dict[str, list]] = {}
    events = []
    metadata: dict[str, str] = {}
    try:
        with open(path, "rb") as stream:
            reader = make_reader(stream)
            for _, channel, message in reader.iter_messages(log_time_order=True):
                payload = json.loads(message.data)
                if channel.topic == "/cdpr/events":
                    events.append((payload["time"], payload["kind"], payload["message"]))
                    continue
                table = columns.setdefault(channel.topic, {})
                for key, value in payload.items():
                    table.setdefault(key, []).append(value)
            for record in reader.iter_metadata():
                if record.name == "cdpr":
                    metadata = dict(record.metadata)
    except (McapError, ValueError, KeyError, json.JSONDecodeError) as exc:
        raise InvalidInputError(f"{path}: not a cdpr MCAP log ({type(exc).__name__}: {exc})") from None
    channels = {topic: {key: _array(values) for key, values in table.items()} for topic, table in columns.items()}
    return RunLog(channels=channels, events=events, metadata=metadata)


def _array(values: list) -> np.ndarray:
    if values and isinstance(values[0], bool):
        return np.array(values, dtype=bool)
    if values and isinstance(values[0], list):
        return np.array([[math.nan if v is None else v for v in row] for row in values], dtype=float)
    return np.array([math.nan if v is None else v for v in values], dtype=float)


def summary(log: RunLog) -> str:
    """A few lines on a run: steps, timing percentiles, overruns, events, the tracking error."""
    timing = log.channels.get("/cdpr/timing", {})
    lines = []
    meta = log.metadata
    if meta:
        lines.append(f"run             {meta.get('controller', '?')} on {meta.get('hardware', '?')} "
                     f"({meta.get('mode', '?')} mode) at {meta.get('rate', '?')} Hz")
        lines.append(f"stop reason     {meta.get('stop_reason', '?')}")
    steps = len(timing.get("time", []))
    lines.append(f"steps           {steps}")
    for key, label in (("wake_error", "period error"), ("compute", "compute"), ("controller", "controller")):
        x = timing.get(key)
        if x is not None and x.size and np.isfinite(x).any():
            x = x[np.isfinite(x)]
            lines.append(f"{label:<15} p50 {np.percentile(x, 50) * 1e6:8.1f} µs  p99 {np.percentile(x, 99) * 1e6:8.1f} µs"
                         f"  max {x.max() * 1e6:8.1f} µs")
    if "overrun" in timing:
        lines.append(f"overruns        {int(timing['overrun'].sum())}")
    truth, ref = log.channels.get("/cdpr/truth"), log.channels.get("/cdpr/reference")
    if truth and ref and len(truth["time"]) == len(ref["time"]) and "position_dim" in meta:
        dim = int(meta["position_dim"])
        err = np.linalg.norm(truth["pose"][:, :dim] - ref["pose"][:, :dim], axis=1)
        lines.append(f"position error  max {err.max() * 1e3:.4f} mm  rms {np.sqrt(np.mean(err**2)) * 1e3:.4f} mm")
    for t, kind, message in log.events:
        lines.append(f"event  {t:9.4f} s  {kind}: {message}")
    return "\n".join(lines)
