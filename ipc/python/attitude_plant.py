"""attitude_plant: a Python client of the attitude plant server, over PyPI's
iceoryx2==0.10.0 (the same iceoryx2 release as the Rust server).

The wire format is declared here as ctypes structures with the type names of
ipc/src/payload.rs (the Rust tests compare every field offset with payload.rs).
Lockstep, as in Rust: create a plant (the reply carries its handle and the layout
of its variables by name: parameters, inputs, states, outputs), step it, save,
restore, reset, destroy. Every request has a deadline; on expiry the client removes
dead nodes (a crashed server is only noticed that way) and raises PlantError. The
deadline travels with the request (CLOCK_MONOTONIC, which time.monotonic_ns reads):
a server that takes it up later drops it. Steps are idempotent (protocol version 3):
each starts from the plant's time of its last reply, and a step the plant has left
is refused with WrongStartTime, the plant taking the server's time and outputs, so
after a failed step just step again.

    client = PlantClient.connect("attitude/plant")
    plant = client.create("RigidSpacecraft", {"J_xx": 5000.0})
    m_y = plant.input_index("M_y")
    u = [0.0] * plant.n_inputs
    u[m_y] = 1.0
    y = plant.step(u, 0.01)          # states, then calculated outputs
    print(plant.output("omega_y"))
"""

import ctypes
import os
import stat
import time

import iceoryx2 as iox2

# iceoryx2 warns on every start that no config file exists; show only errors unless
# IOX2_LOG_LEVEL asks for more.
iox2.set_log_level_from_env_or(iox2.LogLevel.Error)

PROTOCOL_VERSION = 3
MAX_INPUTS = 32
MAX_OUTPUTS = 128
MAX_VARIABLES = 256
MAX_OVERRIDES = 128
MAX_BATCH = 64
MAX_BULK_VALUES = 4096
NAME_LEN = 32
MESSAGE_LEN = 256

STEP, SET_INPUTS, GET_OUTPUTS = 1, 2, 3
CREATE, DESTROY, RESET, DESCRIBE, SAVE, RESTORE, BATCH_STEP = 1, 2, 3, 4, 5, 6, 7

STATUS_NAMES = [
    "Ok", "WrongVersion", "UnknownKind", "UnknownModel", "UnknownPlant", "InvalidArgument",
    "UnknownVariable", "InvalidParameters", "InvalidState", "StepFailed", "TooManyPlants",
    "ModelTooLarge", "Internal", "TooMuchWork", "InvalidSnapshot", "WrongStartTime", "Expired",
    "PlantBusy",
]
IOX2_VERSION_TAG = "iox2v0_10"
WRONG_START_TIME = 15
TYPE_NAMES = ["Real", "Integer", "Boolean"]  # ControlResponse.types; every value travels as a double


class Wake(ctypes.Structure):
    _fields_ = [("wake", ctypes.c_uint32), ("reserved", ctypes.c_uint32), ("client_tag", ctypes.c_uint64)]

    @staticmethod
    def type_name() -> str:
        return "AttitudeWakeV3"


class NamedValue(ctypes.Structure):
    _fields_ = [("name", ctypes.c_uint8 * NAME_LEN), ("value", ctypes.c_double)]

    @staticmethod
    def type_name() -> str:
        return "AttitudeNamedValueV3"


class StepRequest(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("handle", ctypes.c_uint64),
        ("t_start_s", ctypes.c_double),
        ("h_s", ctypes.c_double),
        ("deadline_ns", ctypes.c_uint64),
        ("n_inputs", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("wake", Wake),
        ("inputs", ctypes.c_double * MAX_INPUTS),
    ]

    @staticmethod
    def type_name() -> str:
        return "AttitudeStepRequestV3"


class StepResponse(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("status", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("handle", ctypes.c_uint64),
        ("t_s", ctypes.c_double),
        ("kind", ctypes.c_uint32),
        ("n_outputs", ctypes.c_uint32),
        ("served", ctypes.c_uint64),
        ("work_steps", ctypes.c_uint32),
        ("work_budget_steps", ctypes.c_uint32),
        ("outputs", ctypes.c_double * MAX_OUTPUTS),
        ("message", ctypes.c_uint8 * MESSAGE_LEN),
    ]

    @staticmethod
    def type_name() -> str:
        return "AttitudeStepResponseV3"


class ControlRequest(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("handle", ctypes.c_uint64),
        ("h_s", ctypes.c_double),
        ("rtol", ctypes.c_double),
        ("deadline_ns", ctypes.c_uint64),
        ("wake", Wake),
        ("n_overrides", ctypes.c_uint32),
        ("n_values", ctypes.c_uint32),
        ("n_handles", ctypes.c_uint32),
        ("index", ctypes.c_uint32),
        ("model", ctypes.c_uint8 * NAME_LEN),
        ("handles", ctypes.c_uint64 * MAX_BATCH),
        ("start_times_s", ctypes.c_double * MAX_BATCH),
        ("overrides", NamedValue * MAX_OVERRIDES),
        ("values", ctypes.c_double * MAX_BULK_VALUES),
    ]

    @staticmethod
    def type_name() -> str:
        return "AttitudeControlRequestV3"


class ControlResponse(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("status", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("handle", ctypes.c_uint64),
        ("t_s", ctypes.c_double),
        ("served", ctypes.c_uint64),
        ("kind", ctypes.c_uint32),
        ("n_values", ctypes.c_uint32),
        ("n_parameters", ctypes.c_uint32),
        ("n_inputs", ctypes.c_uint32),
        ("n_states", ctypes.c_uint32),
        ("n_outputs", ctypes.c_uint32),
        ("n_handles", ctypes.c_uint32),
        ("truncated", ctypes.c_uint32),
        ("work_steps", ctypes.c_uint32),
        ("work_budget_steps", ctypes.c_uint32),
        ("statuses", ctypes.c_uint32 * MAX_BATCH),
        ("times_s", ctypes.c_double * MAX_BATCH),
        ("names", (ctypes.c_uint8 * NAME_LEN) * MAX_VARIABLES),
        ("types", ctypes.c_uint8 * MAX_VARIABLES),
        ("values", ctypes.c_double * MAX_BULK_VALUES),
        ("message", ctypes.c_uint8 * MESSAGE_LEN),
    ]

    @staticmethod
    def type_name() -> str:
        return "AttitudeControlResponseV3"


WIRE_TYPES = [Wake, NamedValue, StepRequest, StepResponse, ControlRequest, ControlResponse]


def layout():
    """Every wire type's size and field offsets, for the tests: {"Type.size": n, "Type.field": offset}."""
    out = {}
    for t in WIRE_TYPES:
        out[t.__name__ + ".size"] = ctypes.sizeof(t)
        for name, _ in t._fields_:
            out[t.__name__ + "." + name] = getattr(t, name).offset
    return out


class PlantError(Exception):
    """A refused or failed request: `status` (a server status name, or Deadline,
    ServerGone, Transport, Connect) and one sentence."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status
        self.message = message


def _text(field) -> str:
    raw = bytes(field)
    return raw.split(b"\0", 1)[0].decode("utf-8", "replace")


def _name(text: str):
    raw = text.encode("utf-8")
    if len(raw) > NAME_LEN:
        # repr: the caller's text quoted and escaped, never raw in a message.
        raise PlantError("InvalidArgument", f"The name {text!r} is longer than {NAME_LEN} bytes.")
    return (ctypes.c_uint8 * NAME_LEN)(*raw)


POINTER_FILE = ".attitude-iox2-session"
# iceoryx2 0.10.0's management segment after the prefix, its version word and size
# (ipc/src/session/management.rs; tests/management_segment.rs pins them).
MANAGEMENT_NAME = "9204dd183d1c4d8e1ff592a30766ffa6765aa8b5_node.0_10_0.global_mgmt"
VERSION_WORD = 10 << 16
MANAGEMENT_LEN = 16


def _private_dir(path, uid):
    try:
        st = os.lstat(path)
    except OSError:
        return False
    return stat.S_ISDIR(st.st_mode) and st.st_uid == uid and st.st_mode & 0o077 == 0


def _default_root(uid):
    """The session directory, as ipc/src/session/root.rs finds it: under a private
    XDG_RUNTIME_DIR, else the one $HOME/.attitude-iox2-session names."""
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    if runtime:
        candidate = os.path.join(runtime, "attitude-iox2")
        # iceoryx2's event sockets live there: their paths must fit a Unix socket's
        # 107 bytes (root, "/", a prefix of this length, 39 digits, ".event").
        fits = len(candidate) + 1 + len(f"attitude_{IOX2_VERSION_TAG}_u{uid}_00000000_") + 45 <= 107
        if _private_dir(runtime, uid) and fits:
            return candidate
    pointer = os.path.join(os.environ.get("HOME", "/nonexistent"), POINTER_FILE)
    try:
        st = os.lstat(pointer)
        with open(pointer) as f:
            root = f.read().strip()
    except OSError:
        raise PlantError("Connect", f"No session is named in {pointer!r}; start attitude-plant-server first.")
    if not stat.S_ISREG(st.st_mode) or st.st_uid != uid or not os.path.isabs(root):
        raise PlantError("Connect", f"{pointer!r} is not a session file of uid {uid}; start attitude-plant-server, which writes it.")
    return root


def user_session():
    """This user's iceoryx2 root and prefix, as the Rust side (ipc/src/session.rs) makes them."""
    uid = os.geteuid()
    root = _default_root(uid)
    if not os.path.exists(root):
        raise PlantError("Connect", f"No session directory {root!r} exists; start attitude-plant-server first.")
    if not _private_dir(root, uid):
        raise PlantError("Connect", f"The session directory {root!r} is not a private directory of uid {uid}, so another user could read or block the session; remove it or set XDG_RUNTIME_DIR.")
    try:
        with open(os.path.join(root, "prefix-token")) as f:
            token = f.read().strip()
    except OSError:
        raise PlantError("Connect", f"No session token is in {root!r}; start attitude-plant-server first.")
    return root + "/", f"attitude_{IOX2_VERSION_TAG}_u{uid}_{token}_"


def _prepare_segment(prefix):
    """Makes the management segment of `prefix` private from its first instant, or
    checks the one there, as ipc/src/session/management.rs does: iceoryx2 would make
    it 0666, open to every user, so it is made here first, write-only while written
    and then 0600; one being made by another process is waited for."""
    uid = os.geteuid()
    path = "/dev/shm/" + prefix + MANAGEMENT_NAME
    start = time.monotonic()
    while True:
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o200)
            except FileExistsError:
                continue
            try:
                os.write(fd, VERSION_WORD.to_bytes(8, "little") + bytes(MANAGEMENT_LEN - 8))
                os.fchmod(fd, 0o600)
            finally:
                os.close(fd)
            return
        if st.st_uid != uid:
            raise PlantError("Connect", f"The management segment {path!r} belongs to uid {st.st_uid}; start attitude-plant-server, which moves the default session to a new prefix, or choose another prefix.")
        if st.st_mode & 0o444 == 0:  # being made by another process of the session
            if time.monotonic() - start > 2.0:
                raise PlantError("Connect", f"The management segment {path!r} has stayed half-made for 2 s; start attitude-plant-server, which moves the session.")
            time.sleep(0.001)
            continue
        with open(path, "rb") as f:
            word = f.read(8)
        if not stat.S_ISREG(st.st_mode) or st.st_mode & 0o077 or st.st_size != MANAGEMENT_LEN or int.from_bytes(word, "little") != VERSION_WORD:
            raise PlantError("Connect", f"The management segment {path!r} is damaged or open to other users; start attitude-plant-server, which moves the default session to a fresh prefix.")
        return


class Plant:
    """A plant on the server: its handle, layout by name and latest outputs."""

    def __init__(self, client, model, response):
        self.client = client
        self.model = model
        self.handle = response.handle
        self._layout(response)

    def _layout(self, r):
        self.counts = [r.n_parameters, r.n_inputs, r.n_states, r.n_outputs]
        n = sum(self.counts)
        self.names = [_text(r.names[i]) for i in range(n)]
        self.types = [TYPE_NAMES[r.types[i]] if r.types[i] < len(TYPE_NAMES) else "?" for i in range(n)]
        self.start_values = list(r.values[:n])
        first = self.counts[0] + self.counts[1]
        self.outputs = list(r.values[first:n])
        self.time_s = r.t_s
        # The most internal integrator steps one step may take on the server.
        self.work_budget_steps = r.work_budget_steps

    @property
    def n_inputs(self):
        return self.counts[1]

    def _group(self, g):
        start = sum(self.counts[:g])
        return self.names[start:start + self.counts[g]]

    def input_names(self):
        return self._group(1)

    def output_names(self):
        return self._group(2) + self._group(3)

    def input_index(self, name):
        return self._group(1).index(name)

    def output_index(self, name):
        return self.output_names().index(name)

    def parameter(self, name):
        return self.start_values[self._group(0).index(name)]

    def output(self, name):
        return self.outputs[self.output_index(name)]

    def step(self, inputs, h_s):
        return self.client._step(self, STEP, inputs, h_s)

    def get_outputs(self):
        return self.client._step(self, GET_OUTPUTS, [], 0.0)

    def save(self):
        r = self.client._control(SAVE, handle=self.handle)
        return list(r.values[: r.n_values])

    def restore(self, words):
        r = self.client._control(RESTORE, handle=self.handle, values=words)
        self.outputs = list(r.values[: r.n_values])
        self.time_s = r.t_s

    def reset(self):
        self._layout(self.client._control(RESET, handle=self.handle))

    def destroy(self):
        self.client._control(DESTROY, handle=self.handle)


class PlantClient:
    """A connection to a plant server (busy-polling; one per thread)."""

    def __init__(self, node, step_client, control_client, doorbell, deadline_s):
        self.node = node
        self.step_client = step_client
        self.control_client = control_client
        self.doorbell = doorbell
        self.deadline_s = deadline_s
        self.seq = 0
        self.last_work_steps = 0  # internal steps the last answered request took on the server
        self.step_request = StepRequest()
        self.control_request = ControlRequest()

    @staticmethod
    def connect(service="attitude/plant", prefix=None, deadline_s=1.0, connect_timeout_s=10.0):
        if not deadline_s > 0:
            raise PlantError("InvalidArgument", "The deadline must be longer than zero.")
        root, own_prefix = user_session()
        prefix = prefix or own_prefix
        _prepare_segment(prefix)
        iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
        cfg = iox2.config.default()
        cfg.global_cfg.prefix = iox2.FileName.new(prefix)
        cfg.global_cfg.root_path = iox2.Path.new(root)
        node = iox2.NodeBuilder.new().config(cfg).create(iox2.ServiceType.Ipc)
        start = time.monotonic()

        def open_rr(name, req, resp):
            while True:
                try:
                    return node.service_builder(iox2.ServiceName.new(name)).request_response(req, resp).open()
                except iox2.RequestResponseOpenError as e:
                    if time.monotonic() - start > connect_timeout_s:
                        raise PlantError("Connect", f"No plant server appeared on the service \"{service}\" ({e}); start attitude-plant-server with the same service and prefix.")
                    time.sleep(0.005)

        step_service = open_rr(service + "/step", StepRequest, StepResponse)
        control_service = open_rr(service + "/control", ControlRequest, ControlResponse)
        doorbell = None
        try:
            event = node.service_builder(iox2.ServiceName.new(service + "/wake-server")).event().open()
            doorbell = event.notifier_builder().create()
        except Exception:  # an older server without a doorbell: spinning still works
            doorbell = None
        return PlantClient(node, step_service.client_builder().create(), control_service.client_builder().create(), doorbell, deadline_s)

    def _exchange(self, client, request, response_type):
        self.seq += 1
        request.seq = self.seq
        request.deadline_ns = time.monotonic_ns() + int(self.deadline_s * 1e9)
        pending = client.send_copy(request)
        start = time.monotonic()
        rang = False
        while True:
            response = pending.receive()
            if response is not None:
                r = response_type.from_buffer_copy(response.payload().contents)
                break
            waited = time.monotonic() - start
            if not rang and waited > 50e-6 and self.doorbell is not None:
                self.doorbell.notify()  # a blocking or hybrid server may be asleep
                rang = True
            if not pending.is_connected:
                response = pending.receive()
                if response is not None:
                    r = response_type.from_buffer_copy(response.payload().contents)
                    break
                raise PlantError("ServerGone", "The plant server dropped the request without answering; start it again and reconnect.")
            if waited > self.deadline_s:
                self.node.try_cleanup_dead_nodes()
                raise PlantError("Deadline", f"No response within {self.deadline_s * 1e3:.0f} ms, so the server is gone or stuck; restart it and reconnect.")
        if r.seq != self.seq:
            raise PlantError("Transport", f"The response carries seq {r.seq} but the request had seq {self.seq}.")
        self.last_work_steps = r.work_steps
        if r.status != 0 and not (response_type is StepResponse and r.status == WRONG_START_TIME):
            status = STATUS_NAMES[r.status] if r.status < len(STATUS_NAMES) else f"status {r.status}"
            raise PlantError(status, _text(r.message))
        return r

    def _step(self, plant, kind, inputs, h_s):
        if len(inputs) > MAX_INPUTS:
            raise PlantError("InvalidArgument", f"{len(inputs)} inputs are more than {MAX_INPUTS}.")
        q = self.step_request
        q.version, q.kind, q.handle, q.h_s, q.n_inputs = PROTOCOL_VERSION, kind, plant.handle, h_s, len(inputs)
        q.t_start_s = plant.time_s
        for i, u in enumerate(inputs):
            q.inputs[i] = u
        r = self._exchange(self.step_client, q, StepResponse)
        plant.outputs = list(r.outputs[: r.n_outputs])
        plant.time_s = r.t_s
        if r.status == WRONG_START_TIME:  # resynced: the plant is where the server has it
            raise PlantError("WrongStartTime", _text(r.message))
        return plant.outputs

    def _control(self, kind, handle=0, model=None, overrides=None, values=None, rtol=0.0, h_s=0.0, handles=None,
                 start_times=None):
        q = ControlRequest()
        q.version, q.kind, q.handle, q.rtol, q.h_s = PROTOCOL_VERSION, kind, handle, rtol, h_s
        if model is not None:
            q.model = _name(model)
        for i, (name, value) in enumerate((overrides or {}).items()):
            q.overrides[i] = NamedValue(_name(name), value)
        q.n_overrides = len(overrides or {})
        for i, v in enumerate(values or []):
            q.values[i] = v
        q.n_values = len(values or [])
        for i, h in enumerate(handles or []):
            q.handles[i] = h
        for i, t in enumerate(start_times or []):
            q.start_times_s[i] = t
        q.n_handles = len(handles or [])
        return self._exchange(self.control_client, q, ControlResponse)

    def create(self, model, overrides=None, initial_state=None, rtol=None):
        """Creates a plant of `model` with values by name and an optional full initial state."""
        if len(overrides or {}) > MAX_OVERRIDES:
            raise PlantError("InvalidArgument", f"More than {MAX_OVERRIDES} named values.")
        r = self._control(CREATE, model=model, overrides=overrides, values=initial_state, rtol=rtol or 0.0)
        return Plant(self, model, r)

    def batch_step(self, plants, inputs, h_s):
        """Steps every plant by h_s in one request; inputs[k] for plants[k]."""
        flat = [u for vector in inputs for u in vector]
        r = self._control(BATCH_STEP, values=flat, h_s=h_s, handles=[p.handle for p in plants],
                          start_times=[p.time_s for p in plants])
        at = 0
        for k, p in enumerate(plants):
            n = len(p.outputs)
            p.outputs = list(r.values[at:at + n])
            p.time_s = r.times_s[k]
            at += n
