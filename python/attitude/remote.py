"""Plants on a plant server on another host, over Zenoh (the ``attitude[remote]``
extra: PyPI ``eclipse-zenoh``).

:class:`RemotePlantClient` connects to a server started with ``--zenoh-listen``
(``attitude-plant-server`` built with the ``zenoh`` feature) and has the face of
:class:`attitude.PlantClient`: ``create`` returns a :class:`RemotePlant` with the
face of :class:`attitude.RemotePlant` (``step``, ``set_inputs``, ``refresh``,
``save``, ``restore``, ``reset``, ``destroy``, the ``state``/``outputs`` views ...),
and ``batch`` steps several plants in one request, so a controller written against
one runs against the other. The server answers with the same plant table and checks
as its local clients, so every step equals the local one bit for bit.

    from attitude.remote import RemotePlantClient

    client = RemotePlantClient(connect="tcp/host-a:7447", user="alice", password="a long password")
    plant = client.create("RigidSpacecraft", J_xx=5000.0)
    plant.step([0.0, 0.0, 0.0], 0.01)

The lockstep protocol is the Rust client's (``ipc/src/client.rs``): each request
carries a sequence number its response must echo; each step names the plant time it
starts from, so after a lost reply a step is simply sent again: if the first was
carried out after all, the second is refused (``WrongStartTime``) and the plant takes
the time and outputs the server has. A request the server refuses is an
:class:`attitude.PlantServerError` with the server's status name in ``status`` and
its sentence; a request without a usable response one whose ``status`` is None; a
refusal of the server's Zenoh ingress an :class:`IngressRefusal`; what the client
refuses before sending a ``ValueError``; a failed connection a ``ConnectionError``.
The plants a client creates are its alone: another client, of any user, gets
``UnknownPlant`` for them whatever handle it sends, and when a client closes (or
dies, or its link's lease of 10 s runs out) the server destroys them.
"""

from __future__ import annotations

import threading
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _wire
from ._native import PlantServerError, Snapshot
from ._zenoh_link import IngressRefusal, ZenohLink

__all__ = ["IngressRefusal", "RemotePlant", "RemotePlantClient"]


def _seconds(what: str, s: float) -> float:
    s = float(s)
    if not (s > 0.0 and s != float("inf")):
        raise ValueError(f"the {what} must be a positive number of seconds, not {s}")
    return s


def _at_most(what: str, got: int, want: int) -> None:
    """Refuses more than ``want`` of ``what`` before anything is sent."""
    if got > want:
        raise ValueError(f"{got} {what} were given but {want} are allowed")


def _rejection(code: int, message: np.ndarray) -> PlantServerError:
    """The exception of a response whose status is not Ok."""
    name = _wire.status_name(code)
    sentence = _wire.message_text(message).rstrip(".")
    error = PlantServerError(f"the server refused the request ({name}): {sentence}")
    error.status = name if code < len(_wire.STATUSES) else None
    return error


def _malformed() -> PlantServerError:
    error = PlantServerError("the response is inconsistent with the request")
    error.status = None
    return error


def _values(values, what: str) -> np.ndarray:
    """``values`` as a 1-d float64 array."""
    array = np.ascontiguousarray(values, dtype=np.float64)
    if array.ndim != 1:
        raise ValueError(f"the {what} must be a sequence of numbers, not of shape {array.shape}")
    return array


def _destroyed() -> ValueError:
    return ValueError("the plant was destroyed")


class RemotePlantClient:
    """A connection to a plant server over Zenoh: ``connect`` is the server's
    ``--zenoh-listen`` locator (``tcp/HOST:PORT``, or ``tls/HOST:PORT`` with the
    name its certificate carries and ``tls_root_ca`` the PEM file of the authority
    that signed it), ``user`` and ``password`` a line of its ``--zenoh-credentials``
    (None for a ``--zenoh-anonymous`` server). Each request waits at most
    ``deadline`` seconds for its answer; connecting waits up to ``connect_timeout``
    for the listener and the server. One thread at a time uses it (a lock makes
    others wait their turn)."""

    def __init__(
        self,
        service: str = "attitude/plant",
        *,
        connect: str,
        user: Optional[str] = None,
        password: Optional[str] = None,
        tls_root_ca: Optional[str] = None,
        deadline: float = 1.0,
        connect_timeout: float = 10.0,
    ) -> None:
        deadline = _seconds("deadline", deadline)
        connect_timeout = _seconds("connect timeout", connect_timeout)
        self._service = service
        self._link = ZenohLink(connect, service, user, password, tls_root_ca, deadline, connect_timeout)
        self._lock = threading.Lock()
        self._seq = 0
        self._step_request = np.zeros((), dtype=_wire.STEP_REQUEST)
        self._step_request["version"] = _wire.PROTOCOL_VERSION
        self._control_request = np.zeros((), dtype=_wire.CONTROL_REQUEST)
        self._last_work_steps = 0

    # Exchanges: every request gets the next seq, and its response must echo it.

    def _next_seq(self) -> int:
        self._seq = (self._seq + 1) % (1 << 64)
        return self._seq

    def _exchange(self, key: str, request: np.ndarray, response_type: np.dtype) -> np.void:
        seq = self._next_seq()
        request["seq"] = seq
        response = self._link.exchange(key, request, response_type)
        if int(response["seq"]) != seq:
            error = PlantServerError(f"the response carries seq {int(response['seq'])} but the request had seq {seq}")
            error.status = None
            raise error
        return response

    def _step_exchange(self) -> np.void:
        return self._exchange(self._link.step_key, self._step_request, _wire.STEP_RESPONSE)

    def _new_control(self, kind: str) -> np.ndarray:
        """The control request, cleared, of ``kind``."""
        r = self._control_request
        r[()] = np.zeros((), dtype=_wire.CONTROL_REQUEST)
        r["version"] = _wire.PROTOCOL_VERSION
        r["kind"] = _wire.CONTROL_KINDS[kind]
        return r

    def _control_exchange(self, any_status: bool = False) -> np.void:
        response = self._exchange(self._link.control_key, self._control_request, _wire.CONTROL_RESPONSE)
        if not any_status and response["status"] != _wire.STATUS_OK:
            raise _rejection(int(response["status"]), response["message"])
        return response

    # The calls of attitude.PlantClient.

    def create(
        self,
        model: str,
        *,
        initial_state: Optional[Sequence[float]] = None,
        tolerance: Optional[float] = None,
        **values: float,
    ) -> "RemotePlant":
        """Creates a plant of ``model`` on the server with ``values`` set by name
        (parameters, initial states, initial inputs), then ``initial_state`` (every
        state, in order) if given, integrated at ``tolerance`` (the model's default
        when None)."""
        _at_most("named values", len(values), _wire.MAX_OVERRIDES)
        with self._lock:
            r = self._new_control("Create")
            _wire.encode_name(model, r["model"])
            for slot, (name, value) in zip(r["overrides"], values.items()):
                _wire.encode_name(name, slot["name"])
                slot["value"] = float(value)
            r["n_overrides"] = len(values)
            if initial_state is not None:
                x = _values(initial_state, "initial state")
                _at_most("initial state values", len(x), _wire.MAX_BULK_VALUES)
                r["values"][: len(x)] = x
                r["n_values"] = len(x)
            r["rtol"] = 0.0 if tolerance is None else float(tolerance)
            return RemotePlant(self, self._control_exchange(), model)

    def batch(self, plants: Sequence["RemotePlant"], inputs: Optional[Sequence[Sequence[float]]], h: float) -> None:
        """Steps every plant of ``plants`` by ``h`` seconds in one request, each from
        the time of its last reply with its own inputs (``inputs[k]``; None keeps
        every plant's current inputs). On a refusal of one plant the others are still
        stepped and the error names the first; every plant takes the time and
        outputs the reply has for it."""
        plants = list(plants)
        if len({id(p) for p in plants}) != len(plants):
            raise RuntimeError("a plant appears twice in the batch, or is in use")
        handles = [p._live_handle() for p in plants]
        vectors = [] if inputs is None else [_values(u, "inputs") for u in inputs]
        if not plants or len(plants) > _wire.MAX_BATCH:
            raise ValueError(f"{len(plants)} plants in a batch were given but {_wire.MAX_BATCH} are allowed")
        if vectors and len(vectors) != len(plants):
            raise ValueError(f"{len(vectors)} input vectors were given but {len(plants)} are allowed")
        with self._lock:
            r = self._new_control("BatchStep")
            r["h_s"] = float(h)
            r["n_handles"] = len(plants)
            at = 0
            for k, (plant, handle) in enumerate(zip(plants, handles)):
                r["handles"][k] = handle
                r["start_times_s"][k] = plant._time
                if vectors:
                    u = vectors[k]
                    _at_most("batch inputs", at + len(u), _wire.MAX_BULK_VALUES)
                    r["values"][at : at + len(u)] = u
                    at += len(u)
            r["n_values"] = at
            response = self._control_exchange(any_status=True)
            self._take_batch_reply(plants, response)

    def _take_batch_reply(self, plants: List["RemotePlant"], response: np.void) -> None:
        """Every plant's outputs and time from the batch reply (also those of a batch
        with a refused plant: the others were stepped), then the first refusal."""
        self._last_work_steps = int(response["work_steps"])
        rejected = response["status"] != _wire.STATUS_OK
        if response["n_handles"] != len(plants):
            if rejected:
                raise _rejection(int(response["status"]), response["message"])
            raise _malformed()
        at = 0
        for k, plant in enumerate(plants):
            n = plant._n_outputs
            if at + n > _wire.MAX_BULK_VALUES:
                raise _malformed()
            plant._set_outputs(float(response["times_s"][k]), response["values"][at : at + n])
            at += n
        if rejected:
            raise _rejection(int(response["status"]), response["message"])

    def describe(self, model: str, index: int) -> Dict[str, object]:
        """What the server says of variable ``index`` of ``model`` (parameters,
        inputs, states, outputs in that order): name, unit, group, type, min, max,
        description, start."""
        with self._lock:
            r = self._new_control("Describe")
            _wire.encode_name(model, r["model"])
            r["index"] = int(index)
            response = self._control_exchange()
        fields = _wire.message_text(response["message"]).split("\t", 4)
        fields += [""] * (5 - len(fields))
        name, unit, group, type_, description = fields
        start, low, high = (float(v) for v in response["values"][:3])
        return {
            "name": name,
            "unit": unit,
            "group": group,
            "type": type_,
            "min": low,
            "max": high,
            "description": description,
            "start": start,
        }

    def raw_step(self, request: np.ndarray) -> np.void:
        """Sends ``request`` (a record of :data:`attitude._wire.STEP_REQUEST`) as it is
        but for its ``seq`` and returns the response whatever its status: for tools
        and tests that send what the plant calls never would."""
        copy = np.array(request, dtype=_wire.STEP_REQUEST)
        with self._lock:
            return self._exchange(self._link.step_key, copy, _wire.STEP_RESPONSE).copy()

    def raw_control(self, request: np.ndarray) -> np.void:
        """As :meth:`raw_step`, on the control service."""
        copy = np.array(request, dtype=_wire.CONTROL_REQUEST)
        with self._lock:
            return self._exchange(self._link.control_key, copy, _wire.CONTROL_RESPONSE).copy()

    @property
    def last_work_steps(self) -> int:
        """Internal integrator steps (accepted and rejected) the last step or batch
        took on the server, also when it was refused."""
        return self._last_work_steps

    @property
    def service(self) -> str:
        """The service connected to."""
        return self._service

    @property
    def locator(self) -> str:
        """The server's locator."""
        return self._link.locator

    def close(self) -> None:
        """Ends the session; the server destroys this client's plants."""
        with self._lock:
            self._link.close()

    def __enter__(self) -> "RemotePlantClient":
        return self

    def __exit__(self, *_exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"RemotePlantClient({self._service!r}, connect={self._link.locator!r})"


def _read_only(array: np.ndarray) -> np.ndarray:
    view = array.view()
    view.flags.writeable = False
    return view


class RemotePlant:
    """A plant on a plant server over Zenoh, made by :meth:`RemotePlantClient.create`:
    the face of :class:`attitude.RemotePlant`, each call one round trip. ``state``,
    ``outputs`` and ``all_outputs`` are read-only views that every step rewrites."""

    def __init__(self, client: RemotePlantClient, reply: np.void, model: str) -> None:
        self._client = client
        self._model = model
        counts = [int(reply[n]) for n in ("n_parameters", "n_inputs", "n_states", "n_outputs")]
        n = sum(counts)
        if (
            n != reply["n_values"]
            or n > _wire.MAX_VARIABLES
            or counts[1] > _wire.MAX_INPUTS
            or counts[2] + counts[3] > _wire.MAX_OUTPUTS
        ):
            raise _malformed()
        try:
            names = _wire.names_of(reply, n)
        except (ValueError, UnicodeDecodeError):
            raise _malformed() from None
        bounds = np.cumsum([0] + counts)
        self._names = tuple(tuple(names[bounds[g] : bounds[g + 1]]) for g in range(4))
        self._all_names = names
        self._n_outputs = counts[2] + counts[3]
        self._buffer = np.zeros(self._n_outputs)
        self._all_outputs = _read_only(self._buffer)
        self._state = _read_only(self._buffer[: counts[2]])
        self._outputs = _read_only(self._buffer[counts[2] :])
        self._take_layout_reply(reply)

    def _take_layout_reply(self, reply: np.void) -> None:
        """The handle, start values, time, budget and outputs of a create or reset reply."""
        self._handle: Optional[int] = int(reply["handle"])
        self._start_values = reply["values"][: int(reply["n_values"])].copy()
        first_output = len(self._names[0]) + len(self._names[1])
        self._buffer[:] = self._start_values[first_output : first_output + self._n_outputs]
        self._time = float(reply["t_s"])
        self._work_budget_steps = int(reply["work_budget_steps"])

    def _live_handle(self) -> int:
        if self._handle is None:
            raise _destroyed()
        return self._handle

    def _set_outputs(self, time_s: float, outputs: np.ndarray) -> None:
        """Takes the outputs and time of a reply; a count that is not the layout's
        leaves the plant as it was."""
        if len(outputs) != self._n_outputs:
            raise _malformed()
        self._buffer[:] = outputs
        self._time = time_s

    def _step_kind(self, kind: str, inputs: Optional[Sequence[float]], h: float) -> None:
        handle = self._live_handle()
        u = _values([] if inputs is None else inputs, "inputs")
        _at_most("inputs", len(u), _wire.MAX_INPUTS)
        client = self._client
        with client._lock:
            r = client._step_request
            r["kind"] = _wire.STEP_KINDS[kind]
            r["handle"] = handle
            r["t_start_s"] = self._time
            r["h_s"] = h
            r["deadline_ns"] = 0
            r["n_inputs"] = len(u)
            r["inputs"][: len(u)] = u
            response = client._step_exchange()
            client._last_work_steps = int(response["work_steps"])
        status = int(response["status"])
        resync = status == _wire.STATUS_WRONG_START_TIME
        if status != _wire.STATUS_OK and not resync:
            raise _rejection(status, response["message"])
        if response["handle"] != handle:
            raise _malformed()
        self._set_outputs(float(response["t_s"]), response["outputs"][: int(response["n_outputs"])])
        if resync:
            raise _rejection(status, response["message"])

    def step(self, inputs: Optional[Sequence[float]], h: float) -> None:
        """Holds ``inputs`` (one per model input; None keeps the current ones) over
        exactly ``h`` seconds and advances, in one round trip. If the plant has left
        the time of its last reply (a step whose reply was lost was carried out), the
        step is refused (``WrongStartTime``) and the plant takes the server's time and
        outputs: step again from there."""
        self._step_kind("Step", inputs, float(h))

    def set_inputs(self, inputs: Sequence[float]) -> None:
        """Sets ``inputs`` without stepping (the outputs may depend on them)."""
        self._step_kind("SetInputs", inputs, 0.0)

    def refresh(self) -> None:
        """Fetches the outputs at the current time, changing nothing."""
        self._step_kind("GetOutputs", None, 0.0)

    def save(self) -> Snapshot:
        """Everything that determines the plant's future (restorable here, in another
        plant of the model on any server, or in an ``attitude.Plant``)."""
        handle = self._live_handle()
        with self._client._lock:
            self._client._new_control("Save")["handle"] = handle
            response = self._client._control_exchange()
        words = response["values"][: int(response["n_values"])].copy()
        return Snapshot(self._model, float(response["t_s"]), words)

    def restore(self, snapshot: Snapshot) -> None:
        """Restores a snapshot of a plant of the same model; the plant then continues
        bit for bit as the saved one would. Raises ValueError, the plant unchanged,
        if the snapshot's model or time is not what its words hold."""
        handle = self._live_handle()
        snapshot.check()
        words = np.asarray(snapshot.words, dtype=np.float64)
        _at_most("snapshot words", len(words), _wire.MAX_BULK_VALUES)
        with self._client._lock:
            r = self._client._new_control("Restore")
            r["handle"] = handle
            r["n_values"] = len(words)
            r["values"][: len(words)] = words
            response = self._client._control_exchange()
        self._set_outputs(float(response["t_s"]), response["values"][: int(response["n_values"])])

    def reset(self) -> None:
        """Puts the plant back to the state it was created in."""
        handle = self._live_handle()
        with self._client._lock:
            self._client._new_control("Reset")["handle"] = handle
            response = self._client._control_exchange()
        if [int(response[n]) for n in ("n_parameters", "n_inputs", "n_states", "n_outputs")] != [
            len(g) for g in self._names
        ] or int(response["n_values"]) != len(self._all_names):
            raise _malformed()
        self._take_layout_reply(response)

    def destroy(self) -> None:
        """Destroys the plant on the server; the object can do nothing after."""
        handle = self._live_handle()
        self._handle = None
        with self._client._lock:
            self._client._new_control("Destroy")["handle"] = handle
            self._client._control_exchange()

    @property
    def handle(self) -> int:
        """The server's handle of this plant (the capability to drive it, but only in
        the session that created it)."""
        return self._live_handle()

    @property
    def time(self) -> float:
        """Plant time of the latest outputs [s]: the time the next step starts from."""
        self._live_handle()
        return self._time

    @property
    def work_budget_steps(self) -> int:
        """The most internal integrator steps one step of this plant may take on its
        server: a step that needs more is refused (status ``"TooMuchWork"``), unstepped."""
        self._live_handle()
        return self._work_budget_steps

    @property
    def model(self) -> str:
        """The model's name."""
        return self._model

    @property
    def state(self) -> np.ndarray:
        """The states, a read-only view (rewritten by every step)."""
        return self._state

    @property
    def outputs(self) -> np.ndarray:
        """The calculated outputs, a read-only view (rewritten by every step)."""
        return self._outputs

    @property
    def all_outputs(self) -> np.ndarray:
        """The states then the calculated outputs, a read-only view."""
        return self._all_outputs

    @property
    def start_values(self) -> Dict[str, float]:
        """Every variable's value when the plant was created (or last reset), by name."""
        self._live_handle()
        return dict(zip(self._all_names, (float(v) for v in self._start_values)))

    @property
    def parameter_names(self) -> Tuple[str, ...]:
        """The parameter names."""
        return self._names[0]

    @property
    def input_names(self) -> Tuple[str, ...]:
        """The input names, in the order a step takes them."""
        return self._names[1]

    @property
    def state_names(self) -> Tuple[str, ...]:
        """The state names, in the order of ``state``."""
        return self._names[2]

    @property
    def output_names(self) -> Tuple[str, ...]:
        """The calculated output names, in the order of ``outputs``."""
        return self._names[3]

    def __repr__(self) -> str:
        if self._handle is None:
            return f"RemotePlant({self._model!r}, destroyed)"
        return f"RemotePlant({self._model!r}, t={self._time!r} s)"
