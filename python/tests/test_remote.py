"""attitude.remote over a real plant server's Zenoh listener on 127.0.0.1: a closed
loop of every catalog model steps as over the native local client and in process,
bit for bit; the control calls match the native client's; a wrong password is
refused with a sentence; a bad request gets the server's status and sentence, the
same as the native client's; no other client can drive a plant without its
session; a closed client's plants are destroyed; a late reply is not stepped twice;
QUIC keeps its link for thousands of steps, and QUIC and TLS take the server's
authority and refuse another; the example and the README's example run."""

import math
import re
import signal
import os
import socket
import tempfile
from pathlib import Path

import numpy as np
import pytest

import attitude
from attitude import _wire
from attitude.remote import IngressRefusal, RemotePlantClient
from support import PYTHON_DIR, WORKSPACE, Server, assert_bits_equal, catalog_names, python_command, unique_service, wait_until

USER, PASSWORD = "alice", "correct horse battery staple"
OTHER_USER, OTHER_PASSWORD = "mallory", "mallory's own password"


def free_port() -> int:
    """A TCP port nobody listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ZenohServer(Server):
    """A plant server that also listens on ``tcp/127.0.0.1:PORT`` for the two users."""

    def __init__(self, tag: str, extra=()) -> None:
        self.credentials = Path(tempfile.mkdtemp(prefix="attitude-zenoh-")) / "users"
        self.credentials.write_text(f"{USER}:{PASSWORD}\n{OTHER_USER}:{OTHER_PASSWORD}\n")
        os.chmod(self.credentials, 0o600)
        self.locator = f"tcp/127.0.0.1:{free_port()}"
        listen = ["--zenoh-listen", self.locator, "--zenoh-credentials", str(self.credentials)]
        super().__init__(unique_service(tag), [*listen, *extra])

    def client(self, user: str = USER, password: str = PASSWORD, **options) -> RemotePlantClient:
        return RemotePlantClient(self.service, connect=self.locator, user=user, password=password, **options)

    def stop(self) -> None:
        super().stop()
        self.credentials.unlink(missing_ok=True)
        self.credentials.parent.rmdir()


@pytest.fixture
def zenoh_server():
    s = ZenohServer("zenoh")
    try:
        yield s
    finally:
        s.stop()


def feedback(plant) -> np.ndarray:
    """A bounded law of the plant's own outputs, one value per input: the loop closes
    through whatever each client returned."""
    y = plant.all_outputs
    n = len(plant.input_names)
    return 0.01 * np.tanh(np.resize(y, n) if len(y) else np.zeros(n))


def test_a_closed_loop_of_every_model_over_zenoh_equals_the_local_client_and_in_process(zenoh_server):
    remote = zenoh_server.client()
    local = attitude.PlantClient(zenoh_server.service)
    for model in catalog_names():
        far, near, here = remote.create(model), local.create(model), attitude.Plant(model)
        for name in ("parameter_names", "input_names", "state_names", "output_names"):
            assert getattr(far, name) == getattr(near, name), f"{model} {name}"
        assert far.start_values == near.start_values and far.work_budget_steps == near.work_budget_steps
        assert_bits_equal(far.all_outputs, near.all_outputs, f"{model} created")
        h = attitude.model(model).default_experiment.step_size
        for k in range(40):
            u_far, u_near, u_here = feedback(far), feedback(near), feedback(here)
            far.step(u_far, h)
            near.step(u_near, h)
            here.step(u_here, h)
            assert far.time == near.time == here.time, f"{model} step {k}"
            assert_bits_equal(far.all_outputs, near.all_outputs, f"{model} step {k}, Zenoh against local")
            assert_bits_equal(far.all_outputs, here.all_outputs, f"{model} step {k}, Zenoh against in process")
        assert_bits_equal(far.state, near.state, model)
        assert_bits_equal(far.outputs, near.outputs, model)
        assert remote.last_work_steps == local.last_work_steps, model
        far.destroy()
        near.destroy()
    remote.close()


def test_save_restore_reset_batch_describe_and_inputs_match_the_local_client(zenoh_server):
    remote = zenoh_server.client()
    local = attitude.PlantClient(zenoh_server.service)
    model = "RigidSpacecraft"
    far, near = remote.create(model, J_xx=4000.0), local.create(model, J_xx=4000.0)
    u = [0.1, -0.2, 0.05]
    for _ in range(10):
        far.step(u, 0.01)
        near.step(u, 0.01)
    saved = far.save()
    assert saved == near.save(), "the same snapshot"
    continued = []
    for _ in range(5):
        far.step(u, 0.02)
        continued.append(far.all_outputs.copy())
    with pytest.raises(ValueError, match="but its words hold"):
        far.restore(attitude.Snapshot(saved.model, saved.time + 1.0, saved.words))
    with pytest.raises(ValueError, match="which the catalog has not"):
        far.restore(attitude.Snapshot("NoSuchModel", saved.time, saved.words))
    assert_bits_equal(far.all_outputs, continued[-1], "after the refused restores")
    far.restore(saved)
    assert far.time == near.time
    for k in range(5):
        far.step(u, 0.02)
        assert_bits_equal(far.all_outputs, continued[k], f"step {k} after the restore")
    twin = attitude.Plant(model, J_xx=4000.0)
    twin.restore(saved)
    far.restore(saved)
    far.step(u, 0.02)
    twin.step(u, 0.02)
    assert_bits_equal(far.all_outputs, twin.all_outputs, "a server's snapshot continued in process")
    far.reset()
    assert far.time == 0.0
    assert_bits_equal(far.all_outputs, attitude.Plant(model, J_xx=4000.0).all_outputs, "after the reset")
    far.set_inputs([0.0, 0.0, 1.0])
    near.set_inputs([0.0, 0.0, 1.0])
    far.refresh()

    fars = [remote.create(model) for _ in range(3)]
    nears = [local.create(model) for _ in range(3)]
    inputs = [[0.1 * k, 0.0, -0.1 * k] for k in range(3)]
    remote.batch(fars, inputs, 0.01)
    local.batch(nears, inputs, 0.01)
    remote.batch(fars, None, 0.01)
    local.batch(nears, None, 0.01)
    for k, (f, n) in enumerate(zip(fars, nears)):
        assert f.time == n.time
        assert_bits_equal(f.all_outputs, n.all_outputs, f"batch plant {k}")
    with pytest.raises(RuntimeError, match="twice"):
        remote.batch([fars[0], fars[0]], None, 0.01)
    for index in range(len(attitude.model(model).variables)):
        assert remote.describe(model, index) == local.describe(model, index), index
    for p in [far, *fars]:
        p.destroy()
    with pytest.raises(ValueError, match="destroyed"):
        far.step(None, 0.01)
    remote.close()


def test_a_wrong_password_an_unknown_user_and_no_credentials_are_refused_with_a_sentence(zenoh_server):
    zenoh_server.client().close()
    for what, user, password in [
        ("a wrong password", USER, "wrong"),
        ("another user's password", USER, OTHER_PASSWORD),
        ("an unknown user", "eve", PASSWORD),
        ("no credentials", None, None),
    ]:
        with pytest.raises(ConnectionError) as refused:
            zenoh_server.client(user, password, connect_timeout=3.0)
        assert "refused the session" in str(refused.value), f"{what}: {refused.value}"
        assert "--zenoh-credentials" in str(refused.value), what
    nobody = f"tcp/127.0.0.1:{free_port()}"
    with pytest.raises(ConnectionError, match="nothing accepted a connection"):
        RemotePlantClient(zenoh_server.service, connect=nobody, user=USER, password=PASSWORD, connect_timeout=0.3)
    with pytest.raises(ConnectionError, match="no plant server answered"):
        RemotePlantClient(
            zenoh_server.service + "/nobody", connect=zenoh_server.locator, user=USER, password=PASSWORD, connect_timeout=0.5
        )
    with pytest.raises(ValueError, match="deadline"):
        zenoh_server.client(deadline=0.0)


def test_a_bad_request_gets_the_servers_status_and_sentence_as_over_the_local_client(zenoh_server):
    remote = zenoh_server.client()
    local = attitude.PlantClient(zenoh_server.service)
    model = catalog_names()[0]
    far, near = remote.create(model, tolerance=1e-9), local.create(model, tolerance=1e-9)
    before = (far.time, far.all_outputs.copy())
    u = [0.0] * len(far.input_names)
    bad_steps = [(u, math.nan), (u, -0.01), (u + [1.0], 0.01), ([math.inf] * len(u), 0.01)]
    for inputs, h in bad_steps:
        with pytest.raises(attitude.PlantServerError) as over_zenoh:
            far.step(inputs, h)
        with pytest.raises(attitude.PlantServerError) as over_iceoryx2:
            near.step(inputs, h)
        assert over_zenoh.value.status == over_iceoryx2.value.status == "InvalidArgument"
        assert str(over_zenoh.value) == str(over_iceoryx2.value)
        assert str(over_zenoh.value).startswith("the server refused the request (InvalidArgument): ")
        assert far.time == before[0]
        assert_bits_equal(far.all_outputs, before[1], f"after the refused step {inputs}, {h}")
    for call, status in [
        (lambda c: c.create("Nope"), "UnknownModel"),
        (lambda c: c.create(model, nope=1.0), "UnknownVariable"),
        (lambda c: c.describe(model, 10_000), "InvalidArgument"),
    ]:
        with pytest.raises(attitude.PlantServerError) as over_zenoh:
            call(remote)
        with pytest.raises(attitude.PlantServerError) as over_iceoryx2:
            call(local)
        assert over_zenoh.value.status == status, over_zenoh.value
        assert str(over_zenoh.value) == str(over_iceoryx2.value)
    with pytest.raises(ValueError, match="longer than the protocol"):
        remote.create("M" * 40)
    with pytest.raises(ValueError, match="33 inputs were given but 32 are allowed"):
        far.step([0.0] * 33, 0.01)
    # Requests no plant call sends: another version, an unknown kind.
    request = np.zeros((), dtype=_wire.STEP_REQUEST)
    request["version"], request["kind"], request["handle"], request["h_s"] = 2, 1, far.handle, 0.01
    response = remote.raw_step(request)
    assert _wire.status_name(int(response["status"])) == "WrongVersion"
    assert "version" in _wire.message_text(response["message"])
    request["version"], request["kind"] = _wire.PROTOCOL_VERSION, 99
    response = remote.raw_step(request)
    assert _wire.status_name(int(response["status"])) == "UnknownKind", _wire.message_text(response["message"])
    assert _wire.message_text(response["message"])
    far.refresh()
    assert_bits_equal(far.all_outputs, before[1], "after the raw requests")
    remote.close()


def test_no_other_client_can_drive_a_plant_without_its_session(zenoh_server):
    owner = zenoh_server.client()
    plant = owner.create("RigidSpacecraft")
    for _ in range(5):
        plant.step([0.1, 0.0, 0.0], 0.01)
    before = (plant.time, plant.all_outputs.copy())
    # Another user and the same user in another session, with the plant's handle.
    for intruder in [zenoh_server.client(OTHER_USER, OTHER_PASSWORD), zenoh_server.client()]:
        with pytest.raises(attitude.PlantServerError) as refused:
            intruder.batch([plant], [[1.0, 1.0, 1.0]], 0.5)
        assert refused.value.status == "UnknownPlant", refused.value
        step = np.zeros((), dtype=_wire.STEP_REQUEST)
        step["version"], step["kind"], step["handle"] = _wire.PROTOCOL_VERSION, 1, plant.handle
        step["t_start_s"], step["h_s"], step["n_inputs"] = plant.time, 0.5, 3
        assert _wire.status_name(int(intruder.raw_step(step)["status"])) == "UnknownPlant"
        for kind in ("Destroy", "Reset", "Save"):
            control = np.zeros((), dtype=_wire.CONTROL_REQUEST)
            control["version"], control["kind"] = _wire.PROTOCOL_VERSION, _wire.CONTROL_KINDS[kind]
            control["handle"] = plant.handle
            assert _wire.status_name(int(intruder.raw_control(control)["status"])) == "UnknownPlant", kind
        # A made-up session token is refused by the ingress, before the plant table.
        intruder._link._token = bytes([0x5A] * 16)
        with pytest.raises(IngressRefusal) as forged:
            intruder.raw_step(step)
        assert forged.value.refusal == "UnknownSession" and forged.value.status is None
        assert "knows no session" in str(forged.value)
        intruder.close()
    plant.refresh()
    assert plant.time == before[0]
    assert_bits_equal(plant.all_outputs, before[1], "the owner's plant after the intruders")
    plant.step([0.1, 0.0, 0.0], 0.01)
    owner.close()


def test_a_closed_clients_plants_are_destroyed():
    server = ZenohServer("zenoh-closed", ["--max-plants", "1"])
    try:
        first, second = server.client(), server.client()
        first.create("RigidSpacecraft")
        with pytest.raises(attitude.PlantServerError) as full:
            second.create("RigidSpacecraft")
        assert full.value.status == "TooManyPlants"
        first.close()

        def created() -> bool:
            try:
                second.create("RigidSpacecraft")
                return True
            except attitude.PlantServerError as e:
                assert e.status == "TooManyPlants", e
                return False

        assert wait_until(created, timeout=10.0), "the closed client's plant was never destroyed"
        second.close()
    finally:
        server.stop()


def test_the_example_detumbles_over_zenoh_bit_for_bit_as_in_process(zenoh_server):
    done = python_command(
        str(PYTHON_DIR / "examples" / "zenoh_detumble.py"),
        "--connect",
        zenoh_server.locator,
        "--service",
        zenoh_server.service,
        "--user",
        USER,
        "--duration",
        "10",
        env={**os.environ, "ATTITUDE_ZENOH_PASSWORD": PASSWORD},
    )
    assert done.returncode == 0, done.stdout + done.stderr
    last = done.stdout.strip().splitlines()[-1]
    assert "steps: 1000, equal to in process: yes" in last, last
    # From 0.37 rad/s, damped at 0.5 /s for 10 s: below 0.01 rad/s.
    assert float(last.removeprefix("final rate: ").split(" ")[0]) < 0.01, last


def test_the_readmes_zenoh_example_runs(zenoh_server, monkeypatch):
    text = (WORKSPACE / "README.md").read_text()
    section = text.split("\n### Across machines, over Zenoh\n", 1)[1].split("\n## ", 1)[0]
    (block,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    code = (
        block.replace('"tcp/host-a:7447"', repr(zenoh_server.locator))
        .replace('"alice"', repr(USER))
        .replace("RemotePlantClient(connect=", f"RemotePlantClient({zenoh_server.service!r}, connect=")
    )
    monkeypatch.setenv("ATTITUDE_ZENOH_PASSWORD", PASSWORD)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    local = attitude.Plant("RigidSpacecraft", J_xx=5000.0)
    for _ in range(100):
        local.step([-2000.0 * local.state[0], 0.0, 0.0], 0.01)
    assert namespace["snapshot"] == local.save()


def test_a_step_whose_reply_came_too_late_is_not_taken_twice(zenoh_server):
    client = zenoh_server.client(deadline=0.3)
    plant = client.create("RigidSpacecraft")
    twin = attitude.Plant("RigidSpacecraft")
    u = [0.2, -0.1, 0.3]
    plant.step(u, 0.01)
    twin.step(u, 0.01)
    zenoh_server.process.send_signal(signal.SIGSTOP)
    try:
        with pytest.raises(attitude.PlantServerError) as late:
            plant.step(u, 0.01)
        assert late.value.status is None and "no response within" in str(late.value), late.value
    finally:
        zenoh_server.process.send_signal(signal.SIGCONT)
    # The lost request was carried out when the server resumed: stepping again is
    # refused with where the plant is, and the plant takes it (one step, not two).
    with pytest.raises(attitude.PlantServerError) as resynced:
        plant.step(u, 0.01)
    assert resynced.value.status == "WrongStartTime", resynced.value
    twin.step(u, 0.01)
    assert plant.time == twin.time
    assert_bits_equal(plant.all_outputs, twin.all_outputs, "resynced")
    plant.step(u, 0.01)
    twin.step(u, 0.01)
    assert_bits_equal(plant.all_outputs, twin.all_outputs, "after the resync")
    client.close()


def certificates(directory: Path, tag: str):
    """An authority and a certificate for ``localhost`` signed by it, as PEM files:
    (authority, certificate, key)."""
    import datetime

    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID

    def name(text):
        return x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, text)])

    now = datetime.datetime.now(datetime.timezone.utc)
    ca_key, key = ec.generate_private_key(ec.SECP256R1()), ec.generate_private_key(ec.SECP256R1())
    ca = (
        x509.CertificateBuilder()
        .subject_name(name(f"attitude test authority {tag}"))
        .issuer_name(name(f"attitude test authority {tag}"))
        .public_key(ca_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(hours=1))
        .not_valid_after(now + datetime.timedelta(days=1))
        .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
        .sign(ca_key, hashes.SHA256())
    )
    certificate = (
        x509.CertificateBuilder()
        .subject_name(name("localhost"))
        .issuer_name(ca.subject)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(hours=1))
        .not_valid_after(now + datetime.timedelta(days=1))
        .add_extension(x509.SubjectAlternativeName([x509.DNSName("localhost")]), critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    paths = [directory / f"{tag}-{what}.pem" for what in ("ca", "certificate", "key")]
    paths[0].write_bytes(ca.public_bytes(serialization.Encoding.PEM))
    paths[1].write_bytes(certificate.public_bytes(serialization.Encoding.PEM))
    key_pem = key.private_bytes(
        serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption()
    )
    paths[2].write_bytes(key_pem)
    return [str(p) for p in paths]


def free_udp_port() -> int:
    """A UDP port nobody uses now (a quic/ listener's)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_over_quic_and_tls_with_the_servers_authority_and_refused_with_another(tmp_path):
    ca, certificate, key = certificates(tmp_path, "mine")
    foreign_ca = certificates(tmp_path, "foreign")[0]
    quic, tls = f"quic/localhost:{free_udp_port()}", f"tls/localhost:{free_port()}"
    listen = []
    for locator in (quic, tls):
        listen += ["--zenoh-listen", locator.replace("localhost", "127.0.0.1")]
    server = ZenohServer("zenoh-tls", [*listen, "--zenoh-tls-certificate", certificate, "--zenoh-tls-private-key", key])
    try:
        def client(locator, authority, **options):
            return RemotePlantClient(
                server.service, connect=locator, user=USER, password=PASSWORD, tls_root_ca=authority, **options
            )

        # QUIC keeps its link for thousands of steps (Zenoh 1.10's TLS link drops now
        # and then under a steady stream: BENCHMARKS.md).
        over_quic = client(quic, ca)
        plant, twin = over_quic.create("RigidSpacecraft"), attitude.Plant("RigidSpacecraft")
        for k in range(2000):
            u = [0.01 * math.cos(k), -0.02, 0.005]
            plant.step(u, 0.01)
            twin.step(u, 0.01)
            assert_bits_equal(plant.all_outputs, twin.all_outputs, f"step {k} over QUIC")
        over_quic.close()
        over_tls = client(tls, ca)
        plant = over_tls.create("RigidSpacecraft")
        plant.step([0.1, 0.0, 0.0], 0.01)
        over_tls.close()
        for locator in (quic, tls):
            with pytest.raises(ConnectionError, match="refused the session"):
                client(locator, foreign_ca, connect_timeout=1.0)
    finally:
        server.stop()
