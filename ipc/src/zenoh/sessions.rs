//! The server's table of remote sessions: which secret token belongs to which owner
//! of plants, how many of its requests are in flight, and whether its client is
//! still there (its Zenoh liveliness token).
//!
//! A session is opened by the handshake, which draws a random token (16 bytes, the
//! capability every request must carry) and a random public id (which names the
//! client's liveliness token). Its plants belong to an owner key of its own, with
//! [`REMOTE_OWNER_BIT`] set so that it never equals an iceoryx2 node id. It ends when
//! its liveliness token goes (the client closed its session, crashed, or its link's
//! lease ran out), or when none appeared within [`LIVELINESS_GRACE`] of the
//! handshake; the server then destroys its plants at the next housekeeping.

use std::collections::HashMap;
use std::io::Read;
use std::time::{Duration, Instant};

use crate::client_error::RemoteRefusal;
use crate::service::limits::ACTIVE_REQUESTS_PER_CLIENT;
use crate::zenoh::protocol::TOKEN_LEN;

/// Set in the owner key of a remote client, so it never equals an iceoryx2 node id
/// (whose top bits hold a process id).
pub(crate) const REMOTE_OWNER_BIT: u128 = 1 << 127;

/// How long a session may go without a liveliness token after its handshake.
pub(crate) const LIVELINESS_GRACE: Duration = Duration::from_secs(10);

/// A session's secret token.
pub(crate) type Token = [u8; TOKEN_LEN];

#[derive(Debug)]
struct Entry {
    owner: u128,
    id: u64,
    in_flight: usize,
    opened: Instant,
    alive: bool,
}

/// The sessions, by token.
#[derive(Debug)]
pub(crate) struct Sessions {
    by_token: HashMap<Token, Entry>,
    token_of_id: HashMap<u64, Token>,
    capacity: usize,
    next_owner: u64,
}

impl Sessions {
    /// An empty table for at most `capacity` sessions at once.
    pub(crate) fn new(capacity: usize) -> Self {
        Sessions {
            by_token: HashMap::new(),
            token_of_id: HashMap::new(),
            capacity,
            next_owner: 1,
        }
    }

    /// Opens a session with the token and public id `draw` returns; refuses when the
    /// table is full or the draw failed (or collided, which it never should).
    pub(crate) fn open(
        &mut self,
        now: Instant,
        draw: impl FnOnce() -> std::io::Result<(Token, u64)>,
    ) -> Result<(Token, u64), RemoteRefusal> {
        if self.by_token.len() >= self.capacity {
            return Err(RemoteRefusal::Full);
        }
        let (token, id) = draw().map_err(|_| RemoteRefusal::NoRandomness)?;
        if self.by_token.contains_key(&token) || self.token_of_id.contains_key(&id) {
            return Err(RemoteRefusal::NoRandomness);
        }
        let owner = REMOTE_OWNER_BIT | u128::from(self.next_owner);
        self.next_owner += 1;
        let entry = Entry {
            owner,
            id,
            in_flight: 0,
            opened: now,
            alive: false,
        };
        self.by_token.insert(token, entry);
        self.token_of_id.insert(id, token);
        Ok((token, id))
    }

    /// Admits one request of the session with `token`: its owner key, and one more
    /// request in flight. Refuses an unknown token, and a session that already has
    /// as many requests in flight as a local client may.
    pub(crate) fn admit(&mut self, token: &Token) -> Result<u128, RemoteRefusal> {
        let entry = self.by_token.get_mut(token).ok_or(RemoteRefusal::UnknownSession)?;
        if entry.in_flight >= ACTIVE_REQUESTS_PER_CLIENT {
            return Err(RemoteRefusal::Busy);
        }
        entry.in_flight += 1;
        Ok(entry.owner)
    }

    /// One admitted request of `token`'s session was answered (or dropped).
    pub(crate) fn finished(&mut self, token: &Token) {
        if let Some(entry) = self.by_token.get_mut(token) {
            entry.in_flight = entry.in_flight.saturating_sub(1);
        }
    }

    /// The liveliness token of the client with public id `id` appeared (`alive`) or
    /// went; a session whose token went ends.
    pub(crate) fn liveliness(&mut self, id: u64, alive: bool) {
        let Some(token) = self.token_of_id.get(&id).copied() else {
            return;
        };
        if alive {
            if let Some(entry) = self.by_token.get_mut(&token) {
                entry.alive = true;
            }
        } else {
            self.end(&token);
        }
    }

    /// Ends the sessions that never showed a liveliness token within the grace and
    /// returns the owner keys of those that remain.
    pub(crate) fn live_owners(&mut self, now: Instant) -> Vec<u128> {
        let overdue: Vec<Token> = self
            .by_token
            .iter()
            .filter(|(_, e)| !e.alive && now.duration_since(e.opened) >= LIVELINESS_GRACE)
            .map(|(t, _)| *t)
            .collect();
        for token in &overdue {
            self.end(token);
        }
        self.by_token.values().map(|e| e.owner).collect()
    }

    fn end(&mut self, token: &Token) {
        if let Some(entry) = self.by_token.remove(token) {
            self.token_of_id.remove(&entry.id);
        }
    }
}

/// A token and a public id from the system's random source.
pub(crate) fn draw_from_urandom() -> std::io::Result<(Token, u64)> {
    let mut bytes = [0u8; TOKEN_LEN + 8];
    std::fs::File::open("/dev/urandom")?.read_exact(&mut bytes)?;
    let token: Token = bytes[..TOKEN_LEN].try_into().expect("16 bytes");
    let id = u64::from_le_bytes(bytes[TOKEN_LEN..].try_into().expect("8 bytes"));
    Ok((token, id))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(n: u8) -> impl FnOnce() -> std::io::Result<(Token, u64)> {
        move || Ok(([n; TOKEN_LEN], u64::from(n)))
    }

    #[test]
    fn a_token_admits_its_owner_only_while_the_session_lives() {
        let mut s = Sessions::new(4);
        let now = Instant::now();
        let (a, id_a) = s.open(now, fixed(1)).unwrap();
        let (b, _) = s.open(now, fixed(2)).unwrap();
        let owner_a = s.admit(&a).unwrap();
        let owner_b = s.admit(&b).unwrap();
        assert_ne!(owner_a, owner_b);
        assert_ne!(owner_a & REMOTE_OWNER_BIT, 0);
        assert_eq!(s.admit(&[9; TOKEN_LEN]), Err(RemoteRefusal::UnknownSession));
        s.liveliness(id_a, true);
        s.liveliness(id_a, false);
        assert_eq!(
            s.admit(&a),
            Err(RemoteRefusal::UnknownSession),
            "ended with its liveliness"
        );
        assert_eq!(s.live_owners(now), vec![owner_b]);
    }

    #[test]
    fn in_flight_requests_are_bounded_per_session() {
        let mut s = Sessions::new(1);
        let (a, _) = s.open(Instant::now(), fixed(1)).unwrap();
        for _ in 0..ACTIVE_REQUESTS_PER_CLIENT {
            s.admit(&a).unwrap();
        }
        assert_eq!(s.admit(&a), Err(RemoteRefusal::Busy));
        s.finished(&a);
        assert!(s.admit(&a).is_ok());
    }

    #[test]
    fn the_table_is_bounded_and_a_failed_draw_is_refused() {
        let mut s = Sessions::new(1);
        let now = Instant::now();
        s.open(now, fixed(1)).unwrap();
        assert_eq!(s.open(now, fixed(2)), Err(RemoteRefusal::Full));
        let mut t = Sessions::new(2);
        t.open(now, fixed(1)).unwrap();
        assert_eq!(t.open(now, fixed(1)), Err(RemoteRefusal::NoRandomness), "a collision");
        let broken = || Err(std::io::Error::other("no entropy"));
        assert_eq!(t.open(now, broken), Err(RemoteRefusal::NoRandomness));
    }

    #[test]
    fn a_session_without_liveliness_ends_after_the_grace() {
        let mut s = Sessions::new(2);
        let start = Instant::now();
        let (a, _) = s.open(start, fixed(1)).unwrap();
        let (_, id_b) = s.open(start, fixed(2)).unwrap();
        s.liveliness(id_b, true);
        assert_eq!(s.live_owners(start).len(), 2);
        let later = start + LIVELINESS_GRACE;
        assert_eq!(s.live_owners(later).len(), 1, "the silent one ended");
        assert_eq!(s.admit(&a), Err(RemoteRefusal::UnknownSession));
    }

    #[test]
    fn urandom_draws_differ() {
        assert_ne!(draw_from_urandom().unwrap(), draw_from_urandom().unwrap());
    }
}
