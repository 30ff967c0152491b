//! The Zenoh configurations of the server and the client, built from their options.
//!
//! Both turn off scouting (a server is reached only at the locators it was told to
//! listen on, a client connects only where it was told). The server checks its
//! clients' user and password against a dictionary file (Zenoh's `user:password`
//! lines) unless it was told to take anonymous sessions, serves `tls/` endpoints with
//! its certificate and key, and runs Zenoh's access control with everything denied
//! but what a client of the plant protocol does: query the service's three keys,
//! hold a liveliness token under `S/clients/`, and receive the replies to its own
//! queries. So no client can declare a queryable that would receive other clients'
//! queries (and their session tokens) or answer in the server's name, subscribe to
//! anything, or learn the other clients' liveliness tokens.

use std::path::{Path, PathBuf};

use crate::server::ZenohServerOptions;
use crate::zenoh::protocol::Keys;

/// A JSON string literal of `text`.
fn json_string(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn json_list<'a>(items: impl IntoIterator<Item = &'a str>) -> String {
    let items: Vec<String> = items.into_iter().map(json_string).collect();
    format!("[{}]", items.join(", "))
}

fn path_string(path: &Path) -> Result<String, String> {
    path.to_str()
        .map(json_string)
        .ok_or_else(|| format!("the path {} is not valid UTF-8", path.display()))
}

/// Sets `key` of `config` to the JSON5 `value`.
fn set(config: &mut zenoh::Config, key: &str, value: &str) -> Result<(), String> {
    config
        .insert_json5(key, value)
        .map_err(|e| format!("the Zenoh setting {key} = {value} was refused ({e})"))
}

/// Settings both sides share: no scouting.
fn closed(config: &mut zenoh::Config) -> Result<(), String> {
    set(config, "scouting/multicast/enabled", "false")?;
    set(config, "scouting/gossip/enabled", "false")
}

/// Whether an endpoint is an encrypted one: TLS over TCP, or QUIC (TLS 1.3 over UDP),
/// both served with the server's certificate.
fn is_tls(endpoint: &str) -> bool {
    endpoint.starts_with("tls/") || endpoint.starts_with("quic/")
}

/// The server's configuration for `service`, or a sentence saying what is missing.
pub(crate) fn server_config(options: &ZenohServerOptions, service: &str) -> Result<zenoh::Config, String> {
    check_server_options(options)?;
    let mut config = zenoh::Config::default();
    set(&mut config, "mode", "\"peer\"")?;
    set(
        &mut config,
        "listen/endpoints",
        &json_list(options.listen.iter().map(String::as_str)),
    )?;
    set(&mut config, "connect/endpoints", "[]")?;
    closed(&mut config)?;
    if let Some(file) = &options.credentials {
        set(
            &mut config,
            "transport/auth/usrpwd/dictionary_file",
            &path_string(file)?,
        )?;
    }
    if let (Some(certificate), Some(key)) = (&options.tls_certificate, &options.tls_private_key) {
        set(
            &mut config,
            "transport/link/tls/listen_certificate",
            &path_string(certificate)?,
        )?;
        set(&mut config, "transport/link/tls/listen_private_key", &path_string(key)?)?;
    }
    set(&mut config, "access_control", &access_control(service))?;
    Ok(config)
}

/// What a server's options must say before it listens.
fn check_server_options(options: &ZenohServerOptions) -> Result<(), String> {
    if options.listen.is_empty() {
        return Err(
            "the Zenoh ingress needs at least one endpoint to listen on (--zenoh-listen tcp/ADDRESS:PORT)".into(),
        );
    }
    if let Some(bad) = options.listen.iter().find(|e| !(e.starts_with("tcp/") || is_tls(e))) {
        return Err(format!(
            "the Zenoh endpoint {} is none of tcp/, tls/ and quic/, the three this server is built with",
            json_string(bad)
        ));
    }
    if options.credentials.is_none() && !options.anonymous {
        return Err("a Zenoh listener needs --zenoh-credentials FILE (user:password lines), or --zenoh-anonymous to take sessions without a password on a trusted network".into());
    }
    let tls = options.listen.iter().any(|e| is_tls(e));
    let files = options.tls_certificate.is_some() && options.tls_private_key.is_some();
    if tls && !files {
        return Err(
            "a tls/ or quic/ endpoint needs --zenoh-tls-certificate and --zenoh-tls-private-key (PEM files)".into(),
        );
    }
    if !tls && (options.tls_certificate.is_some() || options.tls_private_key.is_some()) {
        return Err("a TLS certificate or key was given but no tls/ or quic/ endpoint to serve it on".into());
    }
    Ok(())
}

/// Zenoh's access control for `service`: deny all but the plant protocol.
fn access_control(service: &str) -> String {
    let keys = Keys::of(service);
    let requests = json_list([keys.open.as_str(), keys.step.as_str(), keys.control.as_str()]);
    let clients = json_list([keys.clients.as_str()]);
    format!(
        r#"{{
  enabled: true,
  default_permission: "deny",
  rules: [
    {{ id: "ask", messages: ["query"], flows: ["ingress"], permission: "allow", key_exprs: {requests} }},
    {{ id: "answer", messages: ["reply"], flows: ["egress"], permission: "allow", key_exprs: {requests} }},
    {{ id: "be-alive", messages: ["liveliness_token"], flows: ["ingress"], permission: "allow", key_exprs: {clients} }},
  ],
  subjects: [ {{ id: "anyone" }} ],
  policies: [ {{ rules: ["ask", "answer", "be-alive"], subjects: ["anyone"] }} ],
}}"#
    )
}

/// What a client needs to reach a server.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ClientLink<'a> {
    /// The server's locator (`tcp/HOST:PORT`, `tls/HOST:PORT` or `quic/HOST:PORT`).
    pub(crate) locator: &'a str,
    /// User and password, if the server asks for them.
    pub(crate) credentials: Option<(&'a str, &'a str)>,
    /// The certificate (PEM) of the authority that signed the server's, for `tls/`
    /// and `quic/`.
    pub(crate) tls_root_ca: Option<&'a PathBuf>,
}

/// The client's configuration.
pub(crate) fn client_config(link: &ClientLink<'_>) -> Result<zenoh::Config, String> {
    let mut config = zenoh::Config::default();
    set(&mut config, "mode", "\"client\"")?;
    set(&mut config, "connect/endpoints", &json_list([link.locator]))?;
    set(&mut config, "listen/endpoints", "[]")?;
    closed(&mut config)?;
    if let Some((user, password)) = link.credentials {
        set(&mut config, "transport/auth/usrpwd/user", &json_string(user))?;
        set(&mut config, "transport/auth/usrpwd/password", &json_string(password))?;
    }
    if let Some(ca) = link.tls_root_ca {
        set(&mut config, "transport/link/tls/root_ca_certificate", &path_string(ca)?)?;
    }
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(listen: &[&str]) -> ZenohServerOptions {
        ZenohServerOptions {
            listen: listen.iter().map(|s| s.to_string()).collect(),
            credentials: Some(PathBuf::from("/etc/attitude/zenoh-users")),
            ..ZenohServerOptions::default()
        }
    }

    #[test]
    fn json_strings_are_escaped() {
        assert_eq!(json_string("a\"b\\c\n"), r#""a\"b\\c\u000a""#);
    }

    #[test]
    fn a_server_without_credentials_or_with_a_stray_certificate_is_refused() {
        let anonymous = ZenohServerOptions {
            credentials: None,
            ..options(&["tcp/127.0.0.1:7447"])
        };
        assert!(
            check_server_options(&anonymous)
                .unwrap_err()
                .contains("--zenoh-credentials")
        );
        assert!(
            check_server_options(&ZenohServerOptions {
                anonymous: true,
                ..anonymous
            })
            .is_ok()
        );
        assert!(check_server_options(&options(&[])).is_err());
        assert!(check_server_options(&options(&["udp/127.0.0.1:7447"])).is_err());
        assert!(
            check_server_options(&options(&["tls/127.0.0.1:7447"]))
                .unwrap_err()
                .contains("certificate")
        );
        let stray = ZenohServerOptions {
            tls_certificate: Some("cert.pem".into()),
            tls_private_key: Some("key.pem".into()),
            ..options(&["tcp/127.0.0.1:7447"])
        };
        assert!(
            check_server_options(&stray)
                .unwrap_err()
                .contains("no tls/ or quic/ endpoint")
        );
        assert!(
            check_server_options(&options(&["quic/127.0.0.1:7447"]))
                .unwrap_err()
                .contains("certificate")
        );
    }

    #[test]
    fn both_configurations_are_accepted_by_zenoh() {
        let tls = ZenohServerOptions {
            tls_certificate: Some("cert.pem".into()),
            tls_private_key: Some("key.pem".into()),
            ..options(&["tcp/127.0.0.1:7447", "tls/127.0.0.1:7448", "quic/127.0.0.1:7449"])
        };
        server_config(&tls, "attitude/plant").unwrap();
        let ca = PathBuf::from("ca.pem");
        client_config(&ClientLink {
            locator: "tls/localhost:7448",
            credentials: Some(("alice", "pa\"ss")),
            tls_root_ca: Some(&ca),
        })
        .unwrap();
    }
}
