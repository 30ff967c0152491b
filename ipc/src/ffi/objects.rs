//! The C ABI's objects and what a call may do with one: every object begins with a
//! word that says it is live, a flag that one call at a time claims, and its contents.
//!
//! A C caller may pass an object that another thread is using, one it freed, or a
//! pointer that never was one. The first is refused at once (the flag); a freed
//! object is told apart because freeing drops the contents but keeps the object's
//! shell, its word saying "freed", among the last [`QUARANTINE`] freed objects of its
//! kind: a call on it, or a second free, is refused with a sentence saying it was
//! freed. Beyond that, as after `free` in C, the memory is gone: a call on an object
//! freed longer ago, or on a pointer that never was one, may read anything (it is
//! refused when the word is not a live object's, but reading it may itself crash).

use std::cell::UnsafeCell;
use std::collections::VecDeque;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// How many freed objects of each kind keep their shell (a few words each), so that
/// a call on one of them is told it was freed.
pub const QUARANTINE: usize = 4096;

/// The word of an object that was freed.
const FREED: u64 = 0x6672_6565_645f_5f5f;

/// A kind of object of the C ABI.
pub trait Kind: Sized + 'static {
    /// The word of a live object of this kind.
    const LIVE: u64;
    /// Its name in sentences ("client", "plant").
    const NAME: &'static str;
    /// The function that frees it.
    const FREE: &'static str;
    /// The freed shells of this kind, oldest first.
    fn quarantine() -> &'static Mutex<VecDeque<usize>>;
}

/// An object of the C ABI: the word, the flag and the contents.
pub struct Object<T> {
    word: AtomicU64,
    busy: AtomicBool,
    /// Reached only while `busy` is claimed; `None` once freed.
    inner: UnsafeCell<Option<Box<T>>>,
}

/// Why a call cannot use an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Misuse {
    /// Another thread is using it (or one call names it twice).
    InUse,
    /// It was freed.
    Freed,
    /// It is not a live object of this kind.
    NotOurs,
}

impl Misuse {
    /// The sentence a call returns for it, for an object of kind `K`.
    pub fn sentence<K: Kind>(self) -> String {
        match self {
            Misuse::InUse => format!(
                "The {} is in use by another thread at the same time, or named twice in one call; use one {} per thread or a lock around it",
                K::NAME,
                K::NAME
            ),
            Misuse::Freed => format!(
                "The {} was freed ({}) and cannot be used any more; this call did nothing",
                K::NAME,
                K::FREE
            ),
            Misuse::NotOurs => format!(
                "The pointer is not a live {} of this library (it never was one, or was freed long ago); this call did nothing",
                K::NAME
            ),
        }
    }
}

/// An object's flag, claimed for one call (released when dropped).
pub struct Claim<'a>(&'a AtomicBool);

impl Drop for Claim<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

impl<T: Kind> Object<T> {
    /// A live object holding `inner`, on the heap; the pointer is the caller's.
    pub fn into_raw(inner: T) -> *mut Object<T> {
        Box::into_raw(Box::new(Object {
            word: AtomicU64::new(T::LIVE),
            busy: AtomicBool::new(false),
            inner: UnsafeCell::new(Some(Box::new(inner))),
        }))
    }

    /// Claims the object for one call and gives its contents; says why not.
    ///
    /// # Safety
    /// `p` is NULL (refused as [`Misuse::NotOurs`]), an object of this kind, or one
    /// freed at most [`QUARANTINE`] frees ago.
    pub unsafe fn claim<'a>(p: *const Object<T>) -> Result<(Claim<'a>, &'a mut T), Misuse> {
        // SAFETY: the caller's promise; only the word and the flag are read first.
        let Some(o) = (unsafe { p.as_ref() }) else {
            return Err(Misuse::NotOurs);
        };
        match o.word.load(Ordering::Acquire) {
            w if w == T::LIVE => {}
            FREED => return Err(Misuse::Freed),
            _ => return Err(Misuse::NotOurs),
        }
        o.busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .map_err(|_| Misuse::InUse)?;
        let claim = Claim(&o.busy);
        // SAFETY: claimed, so no other call reaches the contents now.
        match unsafe { (*o.inner.get()).as_deref_mut() } {
            Some(inner) => Ok((claim, inner)),
            // Freed between the word's check and the claim.
            None => Err(Misuse::Freed),
        }
    }

    /// Frees the object's contents and keeps its shell, marked freed, among the last
    /// [`QUARANTINE`] of its kind (the oldest shell is released). NULL is ignored.
    ///
    /// # Safety
    /// As [`Object::claim`].
    pub unsafe fn free(p: *mut Object<T>) -> Result<(), Misuse> {
        if p.is_null() {
            return Ok(());
        }
        // SAFETY: the caller's promise.
        let (claim, _) = unsafe { Self::claim(p) }?;
        // SAFETY: `p` is live (claimed above).
        let o = unsafe { &*p };
        o.word.store(FREED, Ordering::Release);
        // SAFETY: claimed; the flag stays claimed for good, so no call reaches it again.
        let inner = unsafe { (*o.inner.get()).take() };
        std::mem::forget(claim);
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| drop(inner)));
        let evicted = {
            let mut q = T::quarantine().lock().unwrap_or_else(|e| e.into_inner());
            q.push_back(p as usize);
            (q.len() > QUARANTINE).then(|| q.pop_front()).flatten()
        };
        if let Some(old) = evicted {
            // SAFETY: a shell this function kept (its contents are gone already).
            drop(unsafe { Box::from_raw(old as *mut Object<T>) });
        }
        Ok(())
    }
}
