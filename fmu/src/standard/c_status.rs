//! The C status type every standard returns: the same five values in the same order
//! (`fmi2Status` adds `fmi2Pending`), declared once by [`c_status!`](crate::c_status)
//! with the conversion from [`crate::status::Status`].

/// Declares a standard's C status enum (an `int` in C) with the names of its five
/// values, then any values only it has, and `From<Status>` for it.
#[macro_export]
macro_rules! c_status {
    (
        $(#[$meta:meta])*
        $name:ident: $ok:ident, $warning:ident, $discard:ident, $error:ident, $fatal:ident
        $(, $(#[$extra_meta:meta])* $extra:ident)* $(,)?
    ) => {
        $(#[$meta])*
        #[repr(i32)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $name {
            /// All well.
            $ok = 0,
            /// Something is not right, but the computation can continue.
            $warning = 1,
            /// The call did not complete and the instance is as before it (a step that
            /// could not be taken); the importer may try another way.
            $discard = 2,
            /// The call failed: bad arguments, or a call the state machine forbids.
            $error = 3,
            /// A panic: the instance is corrupted and cannot be used any more.
            $fatal = 4,
            $($(#[$extra_meta])* $extra,)*
        }

        impl From<$crate::status::Status> for $name {
            fn from(status: $crate::status::Status) -> Self {
                match status {
                    $crate::status::Status::Ok => Self::$ok,
                    $crate::status::Status::Warning => Self::$warning,
                    $crate::status::Status::Discard => Self::$discard,
                    $crate::status::Status::Error => Self::$error,
                    $crate::status::Status::Fatal => Self::$fatal,
                }
            }
        }
    };
}
