"""The plant protocol's transport over Zenoh (PyPI ``eclipse-zenoh``), the Python twin
of the Rust client's ``ZenohTransport`` (``ipc/src/zenoh/transport.rs``).

A client opens a Zenoh session to the server's ``--zenoh-listen`` locator with its
user and password (and for ``tls/`` the authority that signed the server's
certificate), then the plant-protocol session: a query on ``S/open`` carrying
``b"ATTZ"``, the protocol version and the four message sizes, whose reply carries the
session's secret 16-byte token and the client's public id. While connected it holds
the liveliness token ``S/clients/<id as 16 hex digits>``; when it goes the server
destroys the client's plants. Every request is a query on ``S/step`` or
``S/control`` with the token and the message's bytes, and its reply, which Zenoh
routes to this querier alone, is the response; a refusal of the server's ingress
is an error reply of one code byte and a sentence.
"""

from __future__ import annotations

import json
import socket
import struct
import time
from typing import Optional, Tuple

import numpy as np
import zenoh

from . import _wire
from ._native import PlantServerError

MAGIC = b"ATTZ"
TOKEN_LEN = 16
#: What the ingress refuses a request or a session for, by code.
REFUSALS = {1: "UnknownSession", 2: "Busy", 3: "Unreadable", 4: "Incompatible", 5: "Full", 6: "NoRandomness"}
_OPEN_REPLY = struct.Struct(f"<4sI{TOKEN_LEN}sQ")


class IngressRefusal(PlantServerError):
    """The server's Zenoh ingress refused a request before its plant table saw it: the
    session is unknown (the server restarted, or lost this client's liveliness), too
    many requests are in flight, or the request is not one of the protocol. ``refusal``
    names why (``"UnknownSession"``, ``"Busy"``, ``"Unreadable"`` ...), ``status`` is
    None, and the message is the server's sentence."""

    refusal: str


def _refusal(payload: bytes) -> Tuple[str, str]:
    """The refusal name and sentence of an error reply."""
    if not payload:
        return "Other(0)", ""
    code = payload[0]
    return REFUSALS.get(code, f"Other({code})"), payload[1:].decode("utf-8", "replace")


def _transport_error(sentence: str) -> PlantServerError:
    """A request that got no usable response (``status`` None)."""
    error = PlantServerError(sentence)
    error.status = None
    return error


def ingress_refusal(payload: bytes) -> IngressRefusal:
    """The exception of an error reply of the ingress."""
    refusal, sentence = _refusal(payload)
    error = IngressRefusal(f"the server's Zenoh ingress refused the request ({refusal}): {sentence.rstrip('.')}")
    error.status = None
    error.refusal = refusal
    return error


def _socket_address(locator: str) -> Optional[Tuple[str, int]]:
    """The host and port of a ``tcp/`` or ``tls/`` locator (Zenoh's ``#...`` and
    ``?...`` suffixes ignored), if it names them: the TCP address to wait for."""
    protocol, _, address = locator.partition("/")
    if protocol not in ("tcp", "tls"):
        return None
    address = address.split("#")[0].split("?")[0]
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        return None
    return host.strip("[]"), int(port)


def client_config(locator: str, user: Optional[str], password: Optional[str], tls_root_ca: Optional[str]):
    """The client's Zenoh configuration: client mode, no scouting, one endpoint, the
    credentials and the TLS root certificate if given (the settings of the Rust
    client's ``client_config``)."""
    config = zenoh.Config()
    settings = [
        ("mode", "client"),
        ("connect/endpoints", [locator]),
        ("listen/endpoints", []),
        ("scouting/multicast/enabled", False),
        ("scouting/gossip/enabled", False),
    ]
    if user is not None and password is not None:
        settings += [("transport/auth/usrpwd/user", user), ("transport/auth/usrpwd/password", password)]
    if tls_root_ca is not None:
        settings.append(("transport/link/tls/root_ca_certificate", str(tls_root_ca)))
    for key, value in settings:
        config.insert_json5(key, json.dumps(value))
    return config


def _open_session(config, locator: str, connect_timeout: float, start: float):
    """The Zenoh session. A listener that takes the TCP connection and then fails the
    Zenoh handshake refused this client (credentials or TLS); one that takes none may
    not be up yet, so it is tried again until the connect timeout. A ``quic/``
    listener (UDP) cannot be probed, so the session itself is tried again until then,
    and a refusal is known only at the timeout."""
    address = _socket_address(locator)
    udp = locator.startswith("quic/")
    while True:
        if address is None or _accepts(address):
            # Zenoh's link-opening timeout (10 s by default), so that an attempt ends
            # within the connect timeout.
            left = max(connect_timeout - (time.monotonic() - start), 0.001)
            config.insert_json5("transport/unicast/open_timeout", str(max(int(left * 1000), 1)))
            try:
                return zenoh.open(config)
            except zenoh.ZError as e:
                if udp and time.monotonic() - start < connect_timeout:
                    time.sleep(0.02)
                    continue
                raise ConnectionError(
                    f"the Zenoh listener at {locator} refused the session ({e}); check the user and password "
                    "against the server's --zenoh-credentials and, for tls/, the root certificate"
                ) from None
        waited = time.monotonic() - start
        if waited >= connect_timeout:
            raise ConnectionError(
                f"nothing accepted a connection at {locator} within {int(waited * 1000)} ms; start "
                "attitude-plant-server with --zenoh-listen there, or check the address and the firewall"
            )
        time.sleep(0.02)


def _accepts(address: Tuple[str, int]) -> bool:
    try:
        socket.create_connection(address, timeout=1.0).close()
        return True
    except OSError:
        return False


def _is_timeout(error) -> bool:
    """Whether an error reply is Zenoh's own at the query's timeout (its sentence
    ``Timeout``, where the ingress's begin with a code byte below 32)."""
    return error.payload.to_bytes() == b"Timeout"


class ZenohLink:
    """One plant-protocol session over Zenoh: ``exchange`` sends a request and returns
    its response; ``close`` ends the session (the server then destroys its plants)."""

    def __init__(
        self,
        locator: str,
        service: str,
        user: Optional[str],
        password: Optional[str],
        tls_root_ca: Optional[str],
        deadline: float,
        connect_timeout: float,
    ) -> None:
        start = time.monotonic()
        self.locator, self.service, self.deadline = locator, service, deadline
        self.step_key, self.control_key = f"{service}/step", f"{service}/control"
        config = client_config(locator, user, password, tls_root_ca)
        self._session = _open_session(config, locator, connect_timeout, start)
        try:
            self._token, client_id = self._handshake(connect_timeout, start)
            self._liveliness = self._session.liveliness().declare_token(f"{service}/clients/{client_id:016x}")
        except BaseException:
            self._session.close()
            raise

    def _handshake(self, connect_timeout: float, start: float) -> Tuple[bytes, int]:
        """Opens the plant-protocol session: retried until a server answers on the
        service or the connect timeout passes."""
        sizes = [_wire.STEP_REQUEST, _wire.STEP_RESPONSE, _wire.CONTROL_REQUEST, _wire.CONTROL_RESPONSE]
        request = MAGIC + struct.pack("<5I", _wire.PROTOCOL_VERSION, *(t.itemsize for t in sizes))
        while True:
            left = max(connect_timeout - (time.monotonic() - start), 0.001)
            replies = self._session.get(
                f"{self.service}/open", payload=request, consolidation=zenoh.ConsolidationMode.NONE, timeout=left
            )
            try:
                reply = replies.recv()
            except zenoh.ZError:
                reply = None
            if reply is not None and not (reply.err is not None and _is_timeout(reply.err)):
                return self._opened(reply)
            waited = time.monotonic() - start
            if waited >= connect_timeout:
                raise ConnectionError(
                    f'no plant server answered on the service "{self.service}" at {self.locator} within '
                    f"{int(waited * 1000)} ms; start attitude-plant-server there with the same --service"
                )
            time.sleep(0.02)

    def _opened(self, reply) -> Tuple[bytes, int]:
        """The token and id of the server's answer to the handshake, or its refusal."""
        if reply.err is not None:
            refusal, sentence = _refusal(reply.err.payload.to_bytes())
            raise ConnectionError(f"the plant server refused to open a session ({refusal}): {sentence.rstrip('.')}")
        data = reply.ok.payload.to_bytes()
        if len(data) != _OPEN_REPLY.size or data[:4] != MAGIC:
            raise ConnectionError(
                f"what answered on {self.service}/open at {self.locator} is not a plant server of this protocol"
            )
        _, _, token, client_id = _OPEN_REPLY.unpack(data)
        return token, client_id

    def exchange(self, key: str, request: np.ndarray, response_type: np.dtype) -> np.void:
        """Sends ``request`` (a 0-d record) with the session token on ``key`` and
        returns the reply as a record of ``response_type``; a lost, late or foreign
        reply is a ``PlantServerError`` whose ``status`` is None."""
        start = time.monotonic()
        try:
            replies = self._session.get(
                key,
                payload=self._token + request.tobytes(),
                consolidation=zenoh.ConsolidationMode.NONE,
                # Sent at once rather than held for a batch: one request at a time is lockstep.
                express=True,
                timeout=self.deadline,
            )
        except zenoh.ZError:
            raise _transport_error(
                "the Zenoh session is closed, so the request could not be sent; reconnect"
            ) from None
        try:
            reply = replies.recv()
        except zenoh.ZError:
            reply = None
        waited = time.monotonic() - start
        if reply is None and waited < self.deadline:
            # The query ended without a reply: no server matched it.
            raise _transport_error("no plant server is connected to the service; start attitude-plant-server")
        if reply is None or (reply.err is not None and waited >= self.deadline and _is_timeout(reply.err)):
            raise _transport_error(
                f"no response within {int(waited * 1000)} ms, so the server is gone or stuck; restart it and "
                "reconnect, or allow a longer deadline"
            )
        if reply.err is not None:
            raise ingress_refusal(reply.err.payload.to_bytes())
        data = reply.ok.payload.to_bytes()
        if len(data) != response_type.itemsize:
            raise _transport_error("the response is inconsistent with the request")
        return np.frombuffer(data, dtype=response_type)[0]

    def close(self) -> None:
        """Withdraws the liveliness token and closes the session."""
        if self._session.is_closed():
            return
        self._liveliness.undeclare()
        self._session.close()
