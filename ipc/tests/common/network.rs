//! What the Zenoh tests and benchmark need of the network: free ports, files removed
//! when they drop, and a certificate authority with a server certificate it signed
//! (made when the test runs, so no key is ever checked in).

use std::net::{TcpListener, UdpSocket};
use std::path::PathBuf;

use crate::common::unique_path;

/// A TCP port nobody listens on now.
pub fn free_tcp_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A UDP port nobody uses now (a `quic/` listener's).
pub fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A file removed when it drops.
pub struct TempFile(pub PathBuf);

impl TempFile {
    /// A new file `text`, its name made of `tag` and ending in `.ext`.
    pub fn with(tag: &str, ext: &str, text: &str) -> Self {
        let path = unique_path(tag, ext);
        std::fs::write(&path, text).unwrap();
        TempFile(path)
    }

    /// The file's path as the server's and clients' options take it.
    pub fn path(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// A certificate authority and a server certificate signed by it, with its key, as PEM files.
pub struct Certificates {
    pub ca: TempFile,
    pub server_certificate: TempFile,
    pub server_key: TempFile,
}

/// A new authority and a certificate for `names` (host names or IP addresses) it signed.
pub fn certificates(tag: &str, names: &[&str]) -> Certificates {
    let mut ca_params = rcgen::CertificateParams::new(Vec::new()).unwrap();
    ca_params.is_ca = rcgen::IsCa::Ca(rcgen::BasicConstraints::Unconstrained);
    ca_params
        .distinguished_name
        .push(rcgen::DnType::CommonName, "attitude test authority");
    ca_params.key_usages = vec![rcgen::KeyUsagePurpose::KeyCertSign, rcgen::KeyUsagePurpose::CrlSign];
    let ca_key = rcgen::KeyPair::generate().unwrap();
    let ca_certificate = ca_params.self_signed(&ca_key).unwrap();
    let issuer = rcgen::Issuer::new(ca_params, ca_key);
    let mut params = rcgen::CertificateParams::new(names.iter().map(|n| n.to_string()).collect::<Vec<_>>()).unwrap();
    params.distinguished_name.push(rcgen::DnType::CommonName, names[0]);
    let key = rcgen::KeyPair::generate().unwrap();
    let certificate = params.signed_by(&key, &issuer).unwrap();
    Certificates {
        ca: TempFile::with(tag, "ca.pem", &ca_certificate.pem()),
        server_certificate: TempFile::with(tag, "cert.pem", &certificate.pem()),
        server_key: TempFile::with(tag, "key.pem", &key.serialize_pem()),
    }
}
