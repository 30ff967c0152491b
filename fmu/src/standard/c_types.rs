//! Declaring a standard's C types: its scalar typedefs ([`c_scalars!`](crate::c_scalars))
//! and its status type ([`c_status!`](crate::c_status)), which every standard has with
//! the same five values in the same order (`fmi2Status` adds `fmi2Pending`).

/// Declares C scalar typedefs, several to a line: `name = Rust type`, each documented
/// as the C scalar it is.
#[macro_export]
macro_rules! c_scalars {
    ($($name:ident = $ty:ty),* $(,)?) => {
        $(
            #[doc = concat!("The C scalar `", stringify!($name), "` (`", stringify!($ty), "`).")]
            pub type $name = $ty;
        )*
    };
}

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
