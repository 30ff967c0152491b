//! Waking a blocked server for remote work.
//!
//! A blocking server sleeps on its `wake-server` event, which local clients notify.
//! Zenoh hands remote requests to callbacks on its own threads, and an iceoryx2
//! notifier of this crate's single-threaded service type cannot be shared with them.
//! So a small thread of the server owns a notifier of that event, and a callback
//! that queued a request while the server announced it would sleep rings this
//! thread's [`Doorbell`]; a spinning server is not rung at all.
//!
//! The server announces its sleep ([`Doorbell::announce_sleep`]), then looks at its
//! queue once more before it blocks; a callback queues, then looks at the
//! announcement. With a sequentially consistent fence on both sides one of the two
//! sees the other, so no request waits for the server's block timeout unless the
//! ring itself is lost (and then it waits that timeout at most).

use std::sync::atomic::{AtomicBool, Ordering, fence};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

use crate::service::{create_node, server_wake_name};
use crate::session::Session;

/// What the callbacks ring and the server announces its sleep on.
#[derive(Debug, Default)]
pub(crate) struct Doorbell {
    asleep: AtomicBool,
    state: Mutex<Bell>,
    rung: Condvar,
}

#[derive(Debug, Default)]
struct Bell {
    rung: bool,
    stop: bool,
}

impl Doorbell {
    /// The server is about to block (it then looks at its queue once more).
    pub(crate) fn announce_sleep(&self) {
        self.asleep.store(true, Ordering::SeqCst);
        fence(Ordering::SeqCst);
    }

    /// The server is awake again.
    pub(crate) fn awake(&self) {
        self.asleep.store(false, Ordering::SeqCst);
    }

    /// After queueing a request: wakes the server if it announced its sleep.
    pub(crate) fn ring_if_asleep(&self) {
        fence(Ordering::SeqCst);
        if self.asleep.swap(false, Ordering::SeqCst) {
            self.ring();
        }
    }

    fn ring(&self) {
        let mut bell = self.state.lock().unwrap_or_else(|p| p.into_inner());
        bell.rung = true;
        self.rung.notify_one();
    }

    fn stop(&self) {
        let mut bell = self.state.lock().unwrap_or_else(|p| p.into_inner());
        bell.stop = true;
        self.rung.notify_one();
    }

    /// Waits for a ring; false when the waker is to stop.
    fn wait(&self) -> bool {
        let mut bell = self.state.lock().unwrap_or_else(|p| p.into_inner());
        while !bell.rung && !bell.stop {
            bell = self.rung.wait(bell).unwrap_or_else(|p| p.into_inner());
        }
        bell.rung = false;
        !bell.stop
    }
}

/// The thread that turns rings into notifications of the server's event; stopped and
/// joined on drop.
pub(crate) struct Waker {
    doorbell: Arc<Doorbell>,
    thread: Option<JoinHandle<()>>,
}

impl Waker {
    /// Starts the thread with its own node in `session`, notifying `service`'s
    /// `wake-server` event; returns once the notifier exists (or why it could not).
    pub(crate) fn start(session: Session, service: &str) -> Result<Self, String> {
        let doorbell = Arc::new(Doorbell::default());
        let bell = Arc::clone(&doorbell);
        let event = server_wake_name(service);
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("zenoh-waker".into())
            .spawn(move || {
                let notifier = match open_notifier(&session, &event) {
                    Ok(n) => {
                        let _ = ready_tx.send(Ok(()));
                        n
                    }
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return;
                    }
                };
                while bell.wait() {
                    let _ = notifier.1.notify();
                }
            })
            .map_err(|e| format!("the Zenoh waker thread could not be started ({e})"))?;
        let waker = Waker {
            doorbell,
            thread: Some(thread),
        };
        match ready_rx.recv() {
            Ok(Ok(())) => Ok(waker),
            Ok(Err(e)) => Err(e),
            Err(_) => Err("the Zenoh waker thread ended before its notifier existed".into()),
        }
    }

    /// The doorbell the callbacks ring.
    pub(crate) fn doorbell(&self) -> &Arc<Doorbell> {
        &self.doorbell
    }
}

impl Drop for Waker {
    fn drop(&mut self) {
        self.doorbell.stop();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The waker's node and its notifier of `event` (the node must outlive the notifier,
/// so both are kept).
fn open_notifier(session: &Session, event: &str) -> Result<(Node<ipc::Service>, Notifier<ipc::Service>), String> {
    let node = create_node(session, "attitude-zenoh-waker")?;
    let name = ServiceName::new(event).map_err(|_| format!("\"{event}\" is not a valid iceoryx2 service name"))?;
    let notifier = node
        .service_builder(&name)
        .event()
        .open()
        .map_err(|e| format!("the server's wake event {event} could not be opened ({e:?})"))?
        .notifier_builder()
        .create()
        .map_err(|e| format!("the Zenoh waker's notifier could not be created ({e:?})"))?;
    Ok((node, notifier))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_reaches_a_sleeper_only() {
        let bell = Doorbell::default();
        bell.ring_if_asleep();
        assert!(!bell.state.lock().unwrap().rung, "an awake server is not rung");
        bell.announce_sleep();
        bell.ring_if_asleep();
        assert!(bell.state.lock().unwrap().rung);
        assert!(bell.wait(), "a ring, not a stop");
        bell.stop();
        assert!(!bell.wait());
    }
}
