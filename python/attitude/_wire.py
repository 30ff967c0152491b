"""The plant protocol's messages (version 3) as numpy record types, for clients that
speak it without the Rust client: :mod:`attitude.remote` over Zenoh.

Each type declares the ``#[repr(C)]`` struct of ``ipc/src/payload.rs`` (the C header
``ipc/include/attitude_plant.h`` declares it once more) field by field in the same
order and with the same C alignment, little-endian (the byte order of every host the
server is built for); ``python/tests/test_remote_wire.py`` compiles the header and
compares every offset, size and constant here with it. Names travel as NUL-padded
UTF-8 bytes, every value as a float64.
"""

from __future__ import annotations

from typing import List

import numpy as np

#: The protocol version every message carries.
PROTOCOL_VERSION = 3
MAX_INPUTS = 32
MAX_OUTPUTS = 128
MAX_VARIABLES = 256
MAX_OVERRIDES = 128
MAX_BATCH = 64
MAX_BULK_VALUES = 4096
NAME_LEN = 32
MESSAGE_LEN = 256

#: Step request kinds (``StepKind``).
STEP_KINDS = {"Step": 1, "SetInputs": 2, "GetOutputs": 3}
#: Control request kinds (``ControlKind``).
CONTROL_KINDS = {"Create": 1, "Destroy": 2, "Reset": 3, "Describe": 4, "Save": 5, "Restore": 6, "BatchStep": 7}
#: The server's statuses by code (``Status``): the names ``PlantServerError.status`` carries.
STATUSES = (
    "Ok",
    "WrongVersion",
    "UnknownKind",
    "UnknownModel",
    "UnknownPlant",
    "InvalidArgument",
    "UnknownVariable",
    "InvalidParameters",
    "InvalidState",
    "StepFailed",
    "TooManyPlants",
    "ModelTooLarge",
    "Internal",
    "TooMuchWork",
    "InvalidSnapshot",
    "WrongStartTime",
    "Expired",
    "PlantBusy",
)
STATUS_OK = 0
STATUS_WRONG_START_TIME = STATUSES.index("WrongStartTime")

U32, U64, F64, U8 = "<u4", "<u8", "<f8", "u1"


def _record(fields) -> np.dtype:
    """A C struct of ``fields`` (name, type[, shape]) with C's alignment."""
    return np.dtype(fields, align=True)


WAKE = _record([("wake", U32), ("reserved", U32), ("client_tag", U64)])
NAMED_VALUE = _record([("name", U8, (NAME_LEN,)), ("value", F64)])
STEP_REQUEST = _record(
    [
        ("version", U32),
        ("kind", U32),
        ("seq", U64),
        ("handle", U64),
        ("t_start_s", F64),
        ("h_s", F64),
        ("deadline_ns", U64),
        ("n_inputs", U32),
        ("reserved", U32),
        ("wake", WAKE),
        ("inputs", F64, (MAX_INPUTS,)),
    ]
)
STEP_RESPONSE = _record(
    [
        ("version", U32),
        ("status", U32),
        ("seq", U64),
        ("handle", U64),
        ("t_s", F64),
        ("kind", U32),
        ("n_outputs", U32),
        ("served", U64),
        ("work_steps", U32),
        ("work_budget_steps", U32),
        ("outputs", F64, (MAX_OUTPUTS,)),
        ("message", U8, (MESSAGE_LEN,)),
    ]
)
CONTROL_REQUEST = _record(
    [
        ("version", U32),
        ("kind", U32),
        ("seq", U64),
        ("handle", U64),
        ("h_s", F64),
        ("rtol", F64),
        ("deadline_ns", U64),
        ("wake", WAKE),
        ("n_overrides", U32),
        ("n_values", U32),
        ("n_handles", U32),
        ("index", U32),
        ("model", U8, (NAME_LEN,)),
        ("handles", U64, (MAX_BATCH,)),
        ("start_times_s", F64, (MAX_BATCH,)),
        ("overrides", NAMED_VALUE, (MAX_OVERRIDES,)),
        ("values", F64, (MAX_BULK_VALUES,)),
    ]
)
CONTROL_RESPONSE = _record(
    [
        ("version", U32),
        ("status", U32),
        ("seq", U64),
        ("handle", U64),
        ("t_s", F64),
        ("served", U64),
        ("kind", U32),
        ("n_values", U32),
        ("n_parameters", U32),
        ("n_inputs", U32),
        ("n_states", U32),
        ("n_outputs", U32),
        ("n_handles", U32),
        ("truncated", U32),
        ("work_steps", U32),
        ("work_budget_steps", U32),
        ("statuses", U32, (MAX_BATCH,)),
        ("times_s", F64, (MAX_BATCH,)),
        ("names", U8, (MAX_VARIABLES, NAME_LEN)),
        ("types", U8, (MAX_VARIABLES,)),
        ("values", F64, (MAX_BULK_VALUES,)),
        ("message", U8, (MESSAGE_LEN,)),
    ]
)

#: Every message type by the C name of its struct (what the layout test compares).
C_STRUCTS = {
    "attitude_wake": WAKE,
    "attitude_wire_named_value": NAMED_VALUE,
    "attitude_step_request": STEP_REQUEST,
    "attitude_step_response": STEP_RESPONSE,
    "attitude_control_request": CONTROL_REQUEST,
    "attitude_control_response": CONTROL_RESPONSE,
}


def status_name(code: int) -> str:
    """The name of a status code (``"status N"`` for a code this client does not know)."""
    return STATUSES[code] if 0 <= code < len(STATUSES) else f"status {code}"


def encode_name(name: str, into: np.ndarray) -> None:
    """Writes ``name`` NUL-padded into the name field ``into``; a name longer than the
    field is a ``ValueError`` (as the native client's)."""
    data = name.encode("utf-8")
    if len(data) > NAME_LEN:
        raise ValueError(f"a name of {len(data)} bytes is longer than the protocol's {NAME_LEN}")
    into[:] = 0
    into[: len(data)] = np.frombuffer(data, dtype=np.uint8)


def decode_name(field: np.ndarray) -> str:
    """The text of a name field, strictly: nonempty UTF-8 up to the first NUL, NUL
    padding after it; anything else is a ``ValueError``."""
    data = field.tobytes()
    text, _, padding = data.partition(b"\0")
    if not text or padding.strip(b"\0"):
        raise ValueError("a name field is empty or has bytes after its NUL")
    return text.decode("utf-8")


def message_text(field: np.ndarray) -> str:
    """A message field for display: up to the first NUL, cut where the UTF-8 breaks."""
    data = field.tobytes().partition(b"\0")[0]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        return data[: e.start].decode("utf-8")


def names_of(response: np.void, count: int) -> List[str]:
    """The first ``count`` names of a control response."""
    return [decode_name(response["names"][i]) for i in range(count)]
