//! The plant protocol over Zenoh (feature `zenoh`): a server with `--zenoh-listen` on
//! 127.0.0.1 and clients over TCP and TLS. Every catalog model steps over Zenoh bit for
//! bit as over the local services; the control calls work; no client can touch
//! another's plants or see its requests; wrong credentials and untrusted certificates
//! are refused; a departed client's plants are destroyed.

mod common;
#[path = "common/network.rs"]
mod network;

use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use attitude::models::CATALOG;
use attitude_ipc::payload::{ControlRequest, Status, StepRequest};
use attitude_ipc::zenoh::{ZenohClient, ZenohOptions};
use attitude_ipc::{ClientOptions, ConnectError, PlantClient, PlantSpec, RemoteRefusal, RequestError, TransportError};
use common::{ProcessGuard, SERVER, assert_bits_equal, reference_plant, unique_prefix, unique_service};
use network::{TempFile, certificates, free_tcp_port, free_udp_port};
use zenoh::Wait;

const USER: &str = "alice";
const PASSWORD: &str = "correct horse battery staple";
const OTHER_USER: &str = "mallory";
const OTHER_PASSWORD: &str = "mallory's own password";

/// A server with a Zenoh listener, and what its clients need.
struct ZenohServer {
    process: ProcessGuard,
    service: String,
    prefix: String,
    locator: String,
    _files: Vec<TempFile>,
}

impl ZenohServer {
    /// Listens on `tcp/127.0.0.1:PORT` with the two users' credentials, plus `extra`.
    fn start(tag: &str, extra: &[&str]) -> Self {
        let credentials = TempFile::with(
            tag,
            "users",
            &format!("{USER}:{PASSWORD}\n{OTHER_USER}:{OTHER_PASSWORD}\n"),
        );
        let locator = format!("tcp/127.0.0.1:{}", free_tcp_port());
        let mut args = vec!["--zenoh-listen", &locator, "--zenoh-credentials"];
        let path = credentials.0.to_str().unwrap().to_string();
        args.push(&path);
        args.extend_from_slice(extra);
        Self::with_args(tag, locator.clone(), &args, vec![credentials])
    }

    fn with_args(tag: &str, locator: String, args: &[&str], files: Vec<TempFile>) -> Self {
        let prefix = unique_prefix(tag);
        let service = unique_service(tag);
        let mut all = vec!["--iox2-prefix", prefix.as_str()];
        all.extend_from_slice(args);
        let process = ProcessGuard::server_with(&service, &all);
        ZenohServer {
            process,
            service,
            prefix,
            locator,
            _files: files,
        }
    }

    fn options(&self, user: &str, password: &str) -> ZenohOptions {
        ZenohOptions::new(&self.locator)
            .with_service(&self.service)
            .with_credentials(user, password)
    }

    fn client(&self) -> ZenohClient {
        ZenohClient::connect_with(self.options(USER, PASSWORD)).expect("connects over Zenoh")
    }

    fn local(&self) -> PlantClient {
        let options = ClientOptions {
            iox2_prefix: Some(self.prefix.clone()),
            ..ClientOptions::default()
        };
        PlantClient::connect_with(&self.service, options).expect("connects locally")
    }
}

fn inputs(n: usize, k: usize) -> Vec<f64> {
    (0..n).map(|i| 0.01 * ((k + i) as f64).cos()).collect()
}

#[test]
fn every_model_steps_over_zenoh_bit_for_bit_as_over_the_local_services() {
    let server = ZenohServer::start("zenoh-models", &[]);
    let mut remote = server.client();
    let mut local = server.local();
    for entry in CATALOG {
        let d = entry.description;
        let mut far = remote
            .create_plant(&PlantSpec::model(d.name))
            .expect("creates over Zenoh");
        let mut near = local.create_plant(&PlantSpec::model(d.name)).unwrap();
        let (mut twin, y0) = reference_plant(d.name, &[]);
        assert_bits_equal("start", far.outputs(), &y0);
        let mut y = y0.clone();
        for k in 0..50 {
            let u = inputs(d.inputs.len(), k);
            let got = remote.step(&mut far, &u, 0.01).expect("steps over Zenoh").to_vec();
            let want = local.step(&mut near, &u, 0.01).unwrap().to_vec();
            assert_bits_equal(&format!("{} step {k}, Zenoh against local", d.name), &got, &want);
            twin.set_inputs(&u).unwrap();
            twin.step(0.01).unwrap();
            twin.all_outputs(&mut y);
            assert_bits_equal(&format!("{} step {k}, Zenoh against in process", d.name), &got, &y);
        }
        assert_eq!(far.time_s().to_bits(), near.time_s().to_bits());
        let described = remote.describe(d.name, 0).unwrap();
        assert_eq!(described, local.describe(d.name, 0).unwrap());
        remote.destroy(far).unwrap();
        local.destroy(near).unwrap();
    }
}

#[test]
fn create_destroy_save_restore_reset_and_batches_work_over_zenoh() {
    let server = ZenohServer::start("zenoh-control", &[]);
    let mut client = server.client();
    let model = "RigidSpacecraft";
    let spec = PlantSpec::model(model).with("J_xx", 4000.0);
    let mut plant = client.create_plant(&spec).unwrap();
    let start = plant.outputs().to_vec();
    let n = plant.layout().n_inputs();
    for k in 0..20 {
        client.step(&mut plant, &inputs(n, k), 0.01).unwrap();
    }
    let snapshot = client.save(&plant).unwrap();
    let continued: Vec<Vec<f64>> = (20..30)
        .map(|k| client.step(&mut plant, &inputs(n, k), 0.01).unwrap().to_vec())
        .collect();
    client.restore(&mut plant, &snapshot).unwrap();
    for (k, want) in (20..30).zip(&continued) {
        let got = client.step(&mut plant, &inputs(n, k), 0.01).unwrap().to_vec();
        assert_bits_equal(&format!("step {k} after the restore"), &got, want);
    }
    client.reset(&mut plant).unwrap();
    assert_bits_equal("after the reset", plant.outputs(), &start);

    // A batch of three steps each plant as a single step of its twin would.
    let mut plants: Vec<_> = (0..3).map(|_| client.create_plant(&spec).unwrap()).collect();
    let mut twins: Vec<_> = (0..3).map(|_| reference_plant(model, &[("J_xx", 4000.0)]).0).collect();
    let us: Vec<Vec<f64>> = (0..3).map(|k| inputs(n, 7 * k)).collect();
    let slices: Vec<&[f64]> = us.iter().map(Vec::as_slice).collect();
    let mut handles: Vec<&mut _> = plants.iter_mut().collect();
    client.batch_step(&mut handles, &slices, 0.02).unwrap();
    for (k, (p, twin)) in plants.iter().zip(&mut twins).enumerate() {
        twin.set_inputs(&us[k]).unwrap();
        twin.step(0.02).unwrap();
        let mut y = vec![0.0; p.outputs().len()];
        twin.all_outputs(&mut y);
        assert_bits_equal(&format!("batch plant {k}"), p.outputs(), &y);
    }
    let mut gone = plant.clone();
    client.destroy(plant).unwrap();
    let err = client.get_outputs(&mut gone).unwrap_err();
    assert_eq!(err.status(), Some(Status::UnknownPlant), "{err}");
    // A refusal of the plant table comes back with its status and sentence.
    let err = client.create_plant(&PlantSpec::model("NoSuchModel")).unwrap_err();
    assert_eq!(err.status(), Some(Status::UnknownModel), "{err}");
}

/// A raw Zenoh session as `user`, for a client that does not follow the protocol.
fn raw_session(locator: &str, user: &str, password: &str) -> zenoh::Session {
    let mut config = zenoh::Config::default();
    for (key, value) in [
        ("mode", "\"client\"".to_string()),
        ("connect/endpoints", format!("[\"{locator}\"]")),
        ("scouting/multicast/enabled", "false".into()),
        ("transport/auth/usrpwd/user", format!("\"{user}\"")),
        ("transport/auth/usrpwd/password", format!("\"{password}\"")),
    ] {
        config.insert_json5(key, &value).unwrap();
    }
    zenoh::open(config).wait().expect("a raw session opens")
}

/// The refusal a raw query of `key` with `payload` gets: its code and its sentence.
fn refusal_of(session: &zenoh::Session, key: &str, payload: Vec<u8>) -> (RemoteRefusal, String) {
    let reply = session
        .get(key)
        .payload(payload)
        .wait()
        .unwrap()
        .recv()
        .expect("an answer");
    let bytes = reply.result().expect_err("refused").payload().to_bytes().to_vec();
    (
        RemoteRefusal::from_code(bytes[0]),
        String::from_utf8(bytes[1..].to_vec()).unwrap(),
    )
}

#[test]
fn no_other_client_can_touch_a_plant_or_see_its_requests() {
    let server = ZenohServer::start("zenoh-intruder", &[]);
    let mut owner = server.client();
    let mut plant = owner.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    let n = plant.layout().n_inputs();
    owner.step(&mut plant, &inputs(n, 0), 0.01).unwrap();
    let before = plant.outputs().to_vec();

    // An eavesdropper with valid credentials of its own listens on everything and
    // offers to answer every key of the service.
    let eavesdropper = raw_session(&server.locator, OTHER_USER, OTHER_PASSWORD);
    let queries = Arc::new(AtomicUsize::new(0));
    let samples = Arc::new(AtomicUsize::new(0));
    let seen = Arc::clone(&queries);
    let _queryable = eavesdropper
        .declare_queryable(format!("{}/**", server.service))
        .callback(move |_| {
            seen.fetch_add(1, Ordering::Relaxed);
        })
        .wait()
        .unwrap();
    let heard = Arc::clone(&samples);
    let _subscriber = eavesdropper
        .declare_subscriber("**")
        .callback(move |_| {
            heard.fetch_add(1, Ordering::Relaxed);
        })
        .wait()
        .unwrap();
    let tokens = Arc::new(AtomicUsize::new(0));
    let counted = Arc::clone(&tokens);
    let _liveliness = eavesdropper
        .liveliness()
        .declare_subscriber(format!("{}/**", server.service))
        .history(true)
        .callback(move |_| {
            counted.fetch_add(1, Ordering::Relaxed);
        })
        .wait()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));

    // Other clients, of another user and of the same user, with the stolen handle.
    let mut intruders = [
        ZenohClient::connect_with(server.options(OTHER_USER, OTHER_PASSWORD)).unwrap(),
        server.client(),
    ];
    let mut after_owner = plant.outputs().to_vec();
    for k in 1..21 {
        after_owner = owner.step(&mut plant, &inputs(n, k), 0.01).unwrap().to_vec();
    }
    for intruder in &mut intruders {
        let mut stolen = plant.clone();
        let refusals = [
            intruder
                .step(&mut stolen, &inputs(n, 99), 0.01)
                .map(|_| ())
                .unwrap_err(),
            intruder.get_outputs(&mut stolen).map(|_| ()).unwrap_err(),
            intruder.save(&stolen).map(|_| ()).unwrap_err(),
            intruder.reset(&mut stolen).unwrap_err(),
            intruder.destroy(stolen.clone()).unwrap_err(),
        ];
        for err in refusals {
            assert_eq!(err.status(), Some(Status::UnknownPlant), "{err}");
        }
    }
    let now = owner.get_outputs(&mut plant).unwrap().to_vec();
    assert_bits_equal("the owner's plant after the intruders", &now, &after_owner);
    assert_ne!(before, now);
    assert_eq!(queries.load(Ordering::Relaxed), 0, "the eavesdropper received a query");
    assert_eq!(samples.load(Ordering::Relaxed), 0, "the eavesdropper received a sample");
    assert_eq!(
        tokens.load(Ordering::Relaxed),
        0,
        "the eavesdropper saw a liveliness token"
    );

    // A step request with a made-up session token is refused before the plant table.
    let mut payload = vec![0x5a; 16];
    payload.resize(16 + size_of::<StepRequest>(), 0);
    let (refusal, sentence) = refusal_of(&eavesdropper, &format!("{}/step", server.service), payload);
    assert_eq!(refusal, RemoteRefusal::UnknownSession, "{sentence}");
    owner.destroy(plant).unwrap();
}

#[test]
fn a_wrong_password_an_unknown_user_and_no_credentials_are_refused() {
    let server = ZenohServer::start("zenoh-auth", &[]);
    drop(server.client());
    let short = |options: ZenohOptions| ZenohOptions {
        connect_timeout: Duration::from_secs(3),
        ..options
    };
    for (what, options) in [
        ("a wrong password", server.options(USER, "wrong")),
        ("another user's password", server.options(USER, OTHER_PASSWORD)),
        ("an unknown user", server.options("eve", PASSWORD)),
        (
            "no credentials",
            ZenohOptions::new(&server.locator).with_service(&server.service),
        ),
    ] {
        let start = Instant::now();
        match ZenohClient::connect_with(short(options)) {
            Err(ConnectError::ZenohRefused { .. }) => {}
            Err(other) => panic!("{what}: refused for the wrong reason: {other}"),
            Ok(_) => panic!("{what}: connected"),
        }
        assert!(
            start.elapsed() < Duration::from_secs(3),
            "{what}: refused only at the timeout"
        );
    }
    let mut client = server.client();
    client.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    // Nothing at a port: unreachable, said as such.
    let nobody = ZenohOptions {
        connect_timeout: Duration::from_millis(300),
        ..ZenohOptions::new(&format!("tcp/127.0.0.1:{}", free_tcp_port())).with_credentials(USER, PASSWORD)
    };
    assert!(matches!(
        ZenohClient::connect_with(nobody),
        Err(ConnectError::ZenohUnreachable { .. })
    ));
}

#[test]
fn a_tls_session_is_had_with_the_servers_authority_and_refused_without_it() {
    let mine = certificates("zenoh-tls", &["localhost"]);
    let foreign = certificates("zenoh-tls-foreign", &["localhost"]);
    let port = free_tcp_port();
    let server = ZenohServer::start(
        "zenoh-tls",
        &[
            "--zenoh-listen",
            &format!("tls/127.0.0.1:{port}"),
            "--zenoh-tls-certificate",
            mine.server_certificate.path(),
            "--zenoh-tls-private-key",
            mine.server_key.path(),
        ],
    );
    let tls = |ca: &TempFile| ZenohOptions {
        connect_timeout: Duration::from_secs(5),
        ..ZenohOptions::new(&format!("tls/localhost:{port}"))
            .with_service(&server.service)
            .with_credentials(USER, PASSWORD)
            .with_tls_root_ca(ca.0.clone())
    };
    // Zenoh 1.10's TLS link now and then closes under a stream of requests
    // (eclipse-zenoh/zenoh#2557, documented): the call fails with a transport error and
    // the client reconnects, as the README tells users to. A session that drops is
    // tried again, up to three; one of them must give its 20 steps bit for bit.
    let mut dropped = Vec::new();
    while let Err(drop) = twenty_steps_bit_for_bit(ZenohClient::connect_with(tls(&mine.ca))) {
        dropped.push(drop);
        assert!(dropped.len() < 3, "every TLS session dropped: {dropped:?}");
    }
    match ZenohClient::connect_with(tls(&foreign.ca)) {
        Err(ConnectError::ZenohRefused { .. }) => {}
        Err(other) => panic!("another authority: refused for the wrong reason: {other}"),
        Ok(_) => panic!("a server certificate of another authority was trusted"),
    }
    // Plain TCP to the TLS port is no session either.
    let plain = ZenohOptions {
        locator: format!("tcp/127.0.0.1:{port}"),
        ..tls(&mine.ca)
    };
    assert!(ZenohClient::connect_with(plain).is_err(), "plain TCP to the TLS port");
}

/// Steps a RigidSpacecraft 20 times over `client`, each step equal bit for bit to the
/// in-process twin's; a transport error (a dropped link) is returned, any other
/// failure panics.
fn twenty_steps_bit_for_bit(client: Result<ZenohClient, ConnectError>) -> Result<(), TransportError> {
    let mut client = client.expect("a TLS session with the right authority");
    let model = "RigidSpacecraft";
    let dropped = |e: RequestError| match e {
        RequestError::Transport(t) => t,
        other => panic!("over TLS: {other}"),
    };
    let mut plant = client.create_plant(&PlantSpec::model(model)).map_err(dropped)?;
    let (mut twin, _) = reference_plant(model, &[]);
    let mut y = vec![0.0; plant.outputs().len()];
    for k in 0..20 {
        let u = inputs(plant.layout().n_inputs(), k);
        let got = client.step(&mut plant, &u, 0.01).map_err(dropped)?.to_vec();
        twin.set_inputs(&u).unwrap();
        twin.step(0.01).unwrap();
        twin.all_outputs(&mut y);
        assert_bits_equal(&format!("step {k} over TLS"), &got, &y);
    }
    Ok(())
}

#[test]
fn a_quic_session_keeps_its_link_for_thousands_of_steps_and_refuses_another_authority() {
    let mine = certificates("zenoh-quic", &["localhost"]);
    let foreign = certificates("zenoh-quic-foreign", &["localhost"]);
    let port = free_udp_port();
    let server = ZenohServer::start(
        "zenoh-quic",
        &[
            "--zenoh-listen",
            &format!("quic/127.0.0.1:{port}"),
            "--zenoh-tls-certificate",
            mine.server_certificate.path(),
            "--zenoh-tls-private-key",
            mine.server_key.path(),
        ],
    );
    let quic = |ca: &TempFile, wait: u64| ZenohOptions {
        connect_timeout: Duration::from_secs(wait),
        ..ZenohOptions::new(&format!("quic/localhost:{port}"))
            .with_service(&server.service)
            .with_credentials(USER, PASSWORD)
            .with_tls_root_ca(ca.0.clone())
    };
    let mut client = ZenohClient::connect_with(quic(&mine.ca, 10)).expect("a QUIC session with the right authority");
    let model = "RigidSpacecraft";
    let mut plant = client.create_plant(&PlantSpec::model(model)).unwrap();
    let (mut twin, _) = reference_plant(model, &[]);
    let mut y = vec![0.0; plant.outputs().len()];
    for k in 0..5000 {
        let u = inputs(plant.layout().n_inputs(), k);
        let got = client
            .step(&mut plant, &u, 0.01)
            .unwrap_or_else(|e| panic!("step {k} over QUIC: {e}"))
            .to_vec();
        twin.set_inputs(&u).unwrap();
        twin.step(0.01).unwrap();
        twin.all_outputs(&mut y);
        assert_bits_equal(&format!("step {k} over QUIC"), &got, &y);
    }
    match ZenohClient::connect_with(quic(&foreign.ca, 2)) {
        Err(ConnectError::ZenohRefused { .. }) => {}
        Err(other) => panic!("another authority: refused for the wrong reason: {other}"),
        Ok(_) => panic!("a server certificate of another authority was trusted over QUIC"),
    }
}

#[test]
fn a_departed_clients_plants_are_destroyed_and_its_token_refused() {
    let server = ZenohServer::start("zenoh-departed", &["--max-plants", "1"]);
    let mut first = server.client();
    first.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    let mut second = server.client();
    let err = second.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap_err();
    assert_eq!(err.status(), Some(Status::TooManyPlants), "{err}");
    drop(first);
    let start = Instant::now();
    loop {
        match second.create_plant(&PlantSpec::model("RigidSpacecraft")) {
            Ok(_) => break,
            Err(e) if start.elapsed() < Duration::from_secs(10) => {
                assert_eq!(e.status(), Some(Status::TooManyPlants), "{e}");
                std::thread::sleep(Duration::from_millis(50));
            }
            Err(e) => panic!("the departed client's plant was never destroyed: {e}"),
        }
    }
}

#[test]
fn a_blocking_server_answers_zenoh_clients_as_they_come() {
    let server = ZenohServer::start("zenoh-blocking", &["--wait", "blocking"]);
    let mut client = server.client();
    client.set_deadline(Duration::from_millis(500));
    let mut plant = client.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    let n = plant.layout().n_inputs();
    for k in 0..50 {
        // Long enough apart that the server is asleep when each request comes.
        std::thread::sleep(Duration::from_millis(2));
        client.step(&mut plant, &inputs(n, k), 0.01).expect("answered");
    }
}

#[test]
fn requests_the_ingress_cannot_take_are_refused_with_a_reason() {
    let server = ZenohServer::start("zenoh-refusals", &["--max-clients", "1"]);
    let _only = server.client();
    match ZenohClient::connect_with(server.options(USER, PASSWORD)) {
        Err(ConnectError::SessionRefused {
            refusal: RemoteRefusal::Full,
            sentence,
        }) => assert!(sentence.contains("remote clients"), "{sentence}"),
        Err(other) => panic!("refused for the wrong reason: {other}"),
        Ok(_) => panic!("a second session beyond --max-clients 1"),
    }
    let raw = raw_session(&server.locator, USER, PASSWORD);
    let ask = |key: &str, payload: Vec<u8>| refusal_of(&raw, &format!("{}/{key}", server.service), payload);
    let (refusal, sentence) = ask("control", vec![1, 2, 3]);
    assert_eq!(refusal, RemoteRefusal::Unreadable, "{sentence}");
    let mut open = b"ATTZ".to_vec();
    open.extend_from_slice(&1u32.to_le_bytes());
    open.extend_from_slice(&[0; 16]);
    let (refusal, sentence) = ask("open", open);
    assert_eq!(refusal, RemoteRefusal::Incompatible, "{sentence}");
    assert!(sentence.contains("protocol"), "{sentence}");
    // A control request of the right size but a stale token.
    let mut payload = vec![0; 16];
    payload.resize(16 + size_of::<ControlRequest>(), 0);
    let (refusal, _) = ask("control", payload);
    assert_eq!(refusal, RemoteRefusal::UnknownSession);
}

#[test]
fn a_client_of_a_server_that_stopped_is_told_so() {
    let mut server = ZenohServer::start("zenoh-stopped", &[]);
    let mut client = server.client();
    client.set_deadline(Duration::from_millis(300));
    let mut plant = client.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    server
        .process
        .terminate(Duration::from_secs(5))
        .expect("stops on SIGTERM");
    match client.get_outputs(&mut plant) {
        Err(RequestError::Transport(
            TransportError::NoServer | TransportError::Deadline { .. } | TransportError::SessionClosed,
        )) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn zenoh_options_without_what_they_need_are_refused_with_a_sentence() {
    let service = unique_service("zenoh-options");
    let port = free_tcp_port();
    let listen = format!("tcp/127.0.0.1:{port}");
    for (args, says) in [
        (vec!["--zenoh-listen", listen.as_str()], "--zenoh-credentials"),
        (vec!["--zenoh-anonymous"], "need --zenoh-listen"),
        (
            vec!["--zenoh-listen", "tls/127.0.0.1:1", "--zenoh-anonymous"],
            "--zenoh-tls-certificate",
        ),
    ] {
        let out = Command::new(SERVER)
            .args(["--service", &service, "--exit-after-idle", "5"])
            .args(&args)
            .stdout(Stdio::null())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} started: {err}");
        assert!(err.contains(says) && err.trim_end().ends_with('.'), "{args:?}: {err}");
    }
}

/// A remote request is worked in slices like a local one (issue 15 item 3 over
/// Zenoh): while a remote neighbour takes two long steps of a fast-spinning plant
/// (about 8 x 10^5 internal steps each), a local light client is answered many times.
/// Answered whole, as remote requests were before, each long step kept the local
/// client waiting for all of it: a handful of light steps in all.
#[test]
fn a_local_client_is_answered_while_a_remote_neighbour_takes_long_steps() {
    let server = ZenohServer::start("zenoh-fair", &[]);
    let mut local = server.local();
    let mut light = local.create_plant(&PlantSpec::model("RigidSpacecraft")).unwrap();
    let busy = Arc::new(AtomicUsize::new(1));
    let neighbour = {
        let options = ZenohOptions {
            deadline: Duration::from_secs(60),
            ..server.options(USER, PASSWORD)
        };
        let busy = busy.clone();
        let mut remote = ZenohClient::connect_with(options).expect("connects over Zenoh");
        let spinning = PlantSpec::model("RigidSpacecraft")
            .with("omega_x", 1e4)
            .with("omega_y", 1e4);
        let mut heavy = remote.create_plant(&spinning).unwrap();
        std::thread::spawn(move || {
            let start = Instant::now();
            for _ in 0..2 {
                remote
                    .step(&mut heavy, &[], 4.0)
                    .expect("a heavy step within the budget");
            }
            busy.store(0, Ordering::SeqCst);
            start.elapsed()
        })
    };
    let mut steps = 0usize;
    while busy.load(Ordering::SeqCst) > 0 {
        local
            .step(&mut light, &[], 1e-3)
            .unwrap_or_else(|e| panic!("a light step beside the remote neighbour failed: {e}"));
        steps += 1;
        std::thread::sleep(Duration::from_micros(500));
    }
    let heavy = neighbour.join().unwrap().as_secs_f64();
    let want = (20.0 * heavy).max(10.0) as usize;
    eprintln!("{steps} light steps beside {heavy:.2} s of a remote neighbour's long steps");
    assert!(
        steps >= want,
        "only {steps} light steps in {heavy:.2} s of a remote neighbour's long steps (want {want})"
    );
}
