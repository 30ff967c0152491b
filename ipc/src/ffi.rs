#![allow(non_camel_case_types)]
// Errors carry the server's sentence inline (Copy, no heap); see client.rs.
#![allow(clippy::result_large_err)]
//! The C ABI of the Rust client (`libattitude_ipc.so`), declared in
//! `include/attitude_plant.h` and wrapped for C++ in `include/attitude_plant.hpp`.
//!
//! Every function is a thin shell: it checks its pointers, catches panics (a panic
//! crossing the C ABI would abort the host), calls [`PlantClient`] and maps the
//! outcome to an `int` status: 0 for success, a server [`Status`] code (1..=14) for a
//! refusal, or one of the client-side codes below. Whenever it returns nonzero and
//! `err` is not NULL, `err` holds the status and one sentence.
//!
//! Objects are opaque: an `attitude_client` (a connection, not thread-safe: one per
//! thread) and an `attitude_plant` (a plant on the server, with its layout and latest
//! outputs). Strings passed in are NUL-terminated UTF-8; strings returned live as
//! long as their object.

use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Duration;

use crate::client::{ClientOptions, PlantClient, PlantHandle, PlantSpec, Snapshot};
use crate::client_error::{RequestError, TransportError};
use crate::message::write_sentence;
use crate::payload::{ControlRequest, ControlResponse, MESSAGE_LEN, StepRequest, StepResponse};
use crate::service::WaitMode;

/// A NULL pointer, a bad count or an option out of range.
pub const ATTITUDE_ERROR_ARGUMENT: c_int = 100;
/// No response within the deadline: the server is gone or stuck.
pub const ATTITUDE_ERROR_DEADLINE: c_int = 101;
/// The server went away (or none is connected).
pub const ATTITUDE_ERROR_SERVER_GONE: c_int = 102;
/// Another transport failure.
pub const ATTITUDE_ERROR_TRANSPORT: c_int = 103;
/// Connecting failed.
pub const ATTITUDE_ERROR_CONNECT: c_int = 104;
/// The library caught a panic (a bug).
pub const ATTITUDE_ERROR_PANIC: c_int = 105;

/// A status and one sentence.
#[repr(C)]
pub struct attitude_error {
    /// The status: 0, a server status (1..=14) or an `ATTITUDE_ERROR_*` code.
    pub status: c_int,
    /// One sentence, UTF-8, NUL-terminated.
    pub message: [c_char; MESSAGE_LEN],
}

/// How a client connects (`attitude_client_options_default` fills it).
#[repr(C)]
pub struct attitude_client_options {
    /// Service name; NULL for `attitude/plant`.
    pub service: *const c_char,
    /// iceoryx2 prefix; NULL for the user's own session.
    pub iox2_prefix: *const c_char,
    /// Deadline of one request [s] (> 0).
    pub deadline_s: f64,
    /// How long to wait for the server at connect [s].
    pub connect_timeout_s: f64,
    /// 0 busy-poll, 1 blocking, 2 hybrid.
    pub wait_mode: c_int,
    /// Hybrid: spin before blocking [s].
    pub spin_s: f64,
}

/// A value by name, for `attitude_plant_create`.
#[repr(C)]
pub struct attitude_named_value {
    /// Variable name, NUL-terminated UTF-8.
    pub name: *const c_char,
    /// Its value, in the variable's unit.
    pub value: f64,
}

/// A connection to a plant server.
pub struct attitude_client {
    client: PlantClient,
}

/// A plant on the server.
pub struct attitude_plant {
    plant: PlantHandle,
    names: Vec<CString>,
}

fn fill(err: *mut attitude_error, status: c_int, args: std::fmt::Arguments<'_>) -> c_int {
    if !err.is_null() {
        // SAFETY: the caller passes a valid attitude_error or NULL.
        let e = unsafe { &mut *err };
        e.status = status;
        let mut field = [0u8; MESSAGE_LEN];
        write_sentence(&mut field, args);
        field[MESSAGE_LEN - 1] = 0;
        for (d, s) in e.message.iter_mut().zip(field) {
            *d = s as c_char;
        }
    }
    status
}

fn request_error(err: *mut attitude_error, e: &RequestError) -> c_int {
    let status = match e {
        RequestError::Rejected(r) => r.code as c_int,
        RequestError::Count { .. } | RequestError::NameTooLong { .. } => ATTITUDE_ERROR_ARGUMENT,
        RequestError::Transport(TransportError::Deadline { .. }) => ATTITUDE_ERROR_DEADLINE,
        RequestError::Transport(TransportError::ServerGone | TransportError::NoServer) => ATTITUDE_ERROR_SERVER_GONE,
        RequestError::Transport(_) => ATTITUDE_ERROR_TRANSPORT,
    };
    match e {
        RequestError::Rejected(r) => fill(err, status, format_args!("{}", r.message())),
        _ => fill(err, status, format_args!("{}", capital(&e.to_string()))),
    }
}

/// `s` with its first letter in upper case (phrases relayed as sentences).
fn capital(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(first) => first.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// Runs `f`, turning a panic into `ATTITUDE_ERROR_PANIC`.
fn guarded(err: *mut attitude_error, f: impl FnOnce() -> c_int) -> c_int {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(status) => status,
        Err(_) => fill(
            err,
            ATTITUDE_ERROR_PANIC,
            format_args!("The attitude client library failed internally (a caught panic)"),
        ),
    }
}

/// A NUL-terminated UTF-8 string, or why not.
unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, String> {
    if p.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: the caller passes a NUL-terminated string.
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| format!("{what} is not valid UTF-8"))
}

macro_rules! require {
    ($err:expr, $cond:expr, $($fmt:tt)+) => {
        if !$cond {
            return fill($err, ATTITUDE_ERROR_ARGUMENT, format_args!($($fmt)+));
        }
    };
}

/// Fills `options` with the defaults (default service, own session, 1 s deadline,
/// 10 s connect timeout, busy poll, 20 us hybrid spin).
///
/// # Safety
/// `options` is NULL or points to a writable `attitude_client_options`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_client_options_default(options: *mut attitude_client_options) {
    if options.is_null() {
        return;
    }
    let d = ClientOptions::default();
    // SAFETY: checked non-NULL; the caller passes a valid struct.
    unsafe {
        *options = attitude_client_options {
            service: std::ptr::null(),
            iox2_prefix: std::ptr::null(),
            deadline_s: d.deadline.as_secs_f64(),
            connect_timeout_s: d.connect_timeout.as_secs_f64(),
            wait_mode: 0,
            spin_s: d.spin.as_secs_f64(),
        }
    };
}

/// Connects to a plant server; on success `*out` owns the connection (free it with
/// `attitude_client_free`).
///
/// # Safety
/// `options` is NULL or valid; `out` is valid; `err` is NULL or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_client_connect(
    options: *const attitude_client_options,
    out: *mut *mut attitude_client,
    err: *mut attitude_error,
) -> c_int {
    // iceoryx2 warns on every start that no config file exists; show only errors
    // unless IOX2_LOG_LEVEL asks for more.
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    guarded(err, || {
        require!(err, !out.is_null(), "The output pointer is NULL");
        // SAFETY: checked; the caller passes a valid pointer.
        unsafe { *out = std::ptr::null_mut() };
        let mut o = ClientOptions::default();
        let mut service = crate::service::DEFAULT_SERVICE.to_string();
        if !options.is_null() {
            // SAFETY: the caller passes a valid struct.
            let c = unsafe { &*options };
            if !c.service.is_null() {
                match unsafe { text(c.service, "The service name") } {
                    Ok(s) => service = s.to_string(),
                    Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
                }
            }
            if !c.iox2_prefix.is_null() {
                match unsafe { text(c.iox2_prefix, "The iceoryx2 prefix") } {
                    Ok(s) => o.iox2_prefix = Some(s.to_string()),
                    Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
                }
            }
            let seconds = |v: f64| Duration::try_from_secs_f64(v).ok();
            match (seconds(c.deadline_s), seconds(c.connect_timeout_s), seconds(c.spin_s)) {
                (Some(d), Some(t), Some(s)) if !d.is_zero() => {
                    o.deadline = d;
                    o.connect_timeout = t;
                    o.spin = s;
                }
                _ => {
                    return fill(
                        err,
                        ATTITUDE_ERROR_ARGUMENT,
                        format_args!(
                            "The deadline must be positive and the connect timeout and spin non-negative numbers of seconds"
                        ),
                    );
                }
            }
            o.wait = match c.wait_mode {
                0 => WaitMode::BusyPoll,
                1 => WaitMode::Blocking,
                2 => WaitMode::Hybrid,
                m => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("The wait mode {m} is not 0, 1 or 2")),
            };
        }
        match PlantClient::connect_with(&service, o) {
            Ok(client) => {
                // SAFETY: checked non-NULL above.
                unsafe { *out = Box::into_raw(Box::new(attitude_client { client })) };
                0
            }
            Err(e) => fill(err, ATTITUDE_ERROR_CONNECT, format_args!("{}", capital(&e.to_string()))),
        }
    })
}

/// Closes a connection (NULL is ignored). The server destroys the plants it held.
///
/// # Safety
/// `client` is NULL or from `attitude_client_connect`, not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_client_free(client: *mut attitude_client) {
    if !client.is_null() {
        // SAFETY: the caller passes a pointer from attitude_client_connect.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(client) })));
    }
}

/// Creates a plant of `model` with `n_overrides` values by name (may be NULL when 0)
/// and relative tolerance `rtol` (0 for the model's). On success `*out` owns the plant
/// object (free it with `attitude_plant_free`).
///
/// # Safety
/// Pointers are valid or NULL as documented; strings are NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_create(
    client: *mut attitude_client,
    model: *const c_char,
    overrides: *const attitude_named_value,
    n_overrides: usize,
    rtol: f64,
    out: *mut *mut attitude_plant,
    err: *mut attitude_error,
) -> c_int {
    guarded(err, || {
        require!(err, !client.is_null() && !out.is_null(), "The client or the output pointer is NULL");
        require!(
            err,
            n_overrides == 0 || !overrides.is_null(),
            "The overrides are NULL but their count is {n_overrides}"
        );
        // SAFETY: checked non-NULL.
        unsafe { *out = std::ptr::null_mut() };
        let c = unsafe { &mut *client };
        let model = match unsafe { text(model, "The model name") } {
            Ok(m) => m,
            Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
        };
        let mut spec = PlantSpec::model(model);
        spec.rtol = (rtol != 0.0).then_some(rtol);
        let given =
            if n_overrides == 0 { &[][..] } else { unsafe { std::slice::from_raw_parts(overrides, n_overrides) } };
        for (i, o) in given.iter().enumerate() {
            match unsafe { text(o.name, "An override's name") } {
                Ok(n) => spec.overrides.push((n, o.value)),
                Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e} (override {i})")),
            }
        }
        match c.client.create_plant(&spec) {
            Ok(plant) => {
                let names =
                    plant.layout().names().iter().map(|n| CString::new(n.as_str()).unwrap_or_default()).collect();
                unsafe { *out = Box::into_raw(Box::new(attitude_plant { plant, names })) };
                0
            }
            Err(e) => request_error(err, &e),
        }
    })
}

/// Frees a plant object (NULL is ignored). It does not destroy the plant on the
/// server: call `attitude_plant_destroy` first, or let the connection's end do it.
///
/// # Safety
/// `plant` is NULL or from `attitude_plant_create`, not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_free(plant: *mut attitude_plant) {
    if !plant.is_null() {
        // SAFETY: the caller passes a pointer from attitude_plant_create.
        drop(unsafe { Box::from_raw(plant) });
    }
}

fn plant_ref<'a>(p: *const attitude_plant) -> Option<&'a attitude_plant> {
    // SAFETY: the caller passes NULL or a live plant.
    unsafe { p.as_ref() }
}

/// Counts of the plant's model: `group` 0 parameters, 1 inputs, 2 states, 3
/// calculated outputs, 4 all outputs of a step (states then calculated), 5 all
/// variables. 0 for NULL or another group.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_count(plant: *const attitude_plant, group: c_int) -> usize {
    plant_ref(plant).map_or(0, |p| {
        let l = p.plant.layout();
        match group {
            0 => l.n_parameters(),
            1 => l.n_inputs(),
            2 => l.n_states(),
            3 => l.n_calculated_outputs(),
            4 => l.n_outputs(),
            5 => l.names().len(),
            _ => 0,
        }
    })
}

/// The name of variable `index` in layout order (parameters, inputs, states,
/// outputs), or NULL past the end.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_variable_name(plant: *const attitude_plant, index: usize) -> *const c_char {
    plant_ref(plant).and_then(|p| p.names.get(index)).map_or(std::ptr::null(), |n| n.as_ptr())
}

/// The type of variable `index` in layout order (`ATTITUDE_VARIABLE_*`), or -1.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_variable_type(plant: *const attitude_plant, index: usize) -> c_int {
    plant_ref(plant).and_then(|p| p.plant.layout().types().get(index)).map_or(-1, |t| c_int::from(*t))
}

/// Looks a name up: `group` 1 gives its index among the inputs, 4 among a step's
/// outputs, 0 among the parameters; -1 if there is none.
///
/// # Safety
/// `name` is NULL or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_index(
    plant: *const attitude_plant,
    group: c_int,
    name: *const c_char,
) -> c_int {
    let (Some(p), Ok(name)) = (plant_ref(plant), unsafe { text(name, "name") }) else { return -1 };
    let l = p.plant.layout();
    let found = match group {
        0 => l.parameter_index(name),
        1 => l.input_index(name),
        4 => l.output_index(name),
        _ => None,
    };
    found.map_or(-1, |i| i as c_int)
}

/// The latest outputs (states, then calculated outputs; `attitude_plant_count(p, 4)`
/// of them), valid until the next request on this plant; NULL for NULL.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_outputs(plant: *const attitude_plant) -> *const f64 {
    plant_ref(plant).map_or(std::ptr::null(), |p| p.plant.outputs().as_ptr())
}

/// Every variable's value at creation (or the last reset), in layout order.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_start_values(plant: *const attitude_plant) -> *const f64 {
    plant_ref(plant).map_or(std::ptr::null(), |p| p.plant.start_values().as_ptr())
}

/// The plant time of the latest outputs [s]; NaN for NULL.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_time(plant: *const attitude_plant) -> f64 {
    plant_ref(plant).map_or(f64::NAN, |p| p.plant.time_s())
}

fn with_both(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    err: *mut attitude_error,
    f: impl FnOnce(&mut PlantClient, &mut PlantHandle) -> Result<(), RequestError>,
) -> c_int {
    guarded(err, || {
        require!(err, !client.is_null() && !plant.is_null(), "The client or the plant is NULL");
        // SAFETY: checked non-NULL; the caller passes live objects.
        let (c, p) = unsafe { (&mut *client, &mut *plant) };
        match f(&mut c.client, &mut p.plant) {
            Ok(()) => 0,
            Err(e) => request_error(err, &e),
        }
    })
}

fn inputs_slice<'a>(inputs: *const f64, n: usize) -> Option<&'a [f64]> {
    if n == 0 {
        Some(&[])
    } else if inputs.is_null() {
        None
    } else {
        // SAFETY: the caller passes n readable doubles.
        Some(unsafe { std::slice::from_raw_parts(inputs, n) })
    }
}

/// Holds `n_inputs` inputs (the model's count, or 0 to keep the current ones) over
/// `h_s` seconds and advances the plant; the new outputs are then at
/// `attitude_plant_outputs`.
///
/// # Safety
/// Pointers are live objects; `inputs` holds `n_inputs` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_step(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    inputs: *const f64,
    n_inputs: usize,
    h_s: f64,
    err: *mut attitude_error,
) -> c_int {
    let Some(u) = inputs_slice(inputs, n_inputs) else {
        return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("The inputs are NULL but their count is {n_inputs}"));
    };
    with_both(client, plant, err, |c, p| c.step(p, u, h_s).map(|_| ()))
}

/// Fetches the outputs at the current time without stepping.
///
/// # Safety
/// Pointers are live objects.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_get_outputs(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    err: *mut attitude_error,
) -> c_int {
    with_both(client, plant, err, |c, p| c.get_outputs(p).map(|_| ()))
}

/// Puts the plant back to the state it was created in.
///
/// # Safety
/// Pointers are live objects.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_reset(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    err: *mut attitude_error,
) -> c_int {
    with_both(client, plant, err, |c, p| c.reset(p))
}

/// Destroys the plant on the server (the object stays until `attitude_plant_free`).
///
/// # Safety
/// Pointers are live objects.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_destroy(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    err: *mut attitude_error,
) -> c_int {
    with_both(client, plant, err, |c, p| c.destroy(p.clone()))
}

/// Saves the plant's state into `words` (room for `capacity`); `*n_words` gets the
/// length (also when the room is too small, with `ATTITUDE_ERROR_ARGUMENT`).
///
/// # Safety
/// Pointers are live objects; `words` has room for `capacity` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_save(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    words: *mut f64,
    capacity: usize,
    n_words: *mut usize,
    err: *mut attitude_error,
) -> c_int {
    if words.is_null() || n_words.is_null() {
        return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("The snapshot buffer or its length pointer is NULL"));
    }
    let mut snapshot: Option<Snapshot> = None;
    let status = with_both(client, plant, err, |c, p| c.save(p).map(|s| snapshot = Some(s)));
    if status != 0 {
        return status;
    }
    let s = snapshot.expect("saved");
    // SAFETY: checked non-NULL.
    unsafe { *n_words = s.words.len() };
    if s.words.len() > capacity {
        return fill(
            err,
            ATTITUDE_ERROR_ARGUMENT,
            format_args!("The snapshot takes {} words but the buffer holds {capacity}", s.words.len()),
        );
    }
    // SAFETY: the caller gives room for `capacity` >= len doubles.
    unsafe { std::ptr::copy_nonoverlapping(s.words.as_ptr(), words, s.words.len()) };
    0
}

/// Restores the plant from `n_words` words saved by `attitude_plant_save` from a
/// plant of the same model.
///
/// # Safety
/// Pointers are live objects; `words` holds `n_words` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_restore(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    words: *const f64,
    n_words: usize,
    err: *mut attitude_error,
) -> c_int {
    let Some(w) = inputs_slice(words, n_words) else {
        return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("The snapshot is NULL but its length is {n_words}"));
    };
    let model = plant_ref(plant).map(|p| p.plant.model().to_string()).unwrap_or_default();
    let snapshot = Snapshot { model, time_s: f64::NAN, words: w.to_vec() };
    with_both(client, plant, err, |c, p| c.restore(p, &snapshot))
}

/// Steps `n_plants` plants of this client by `h_s` in one request; `inputs` holds
/// every plant's inputs in turn (`n_inputs` in all, or 0 to keep them all).
///
/// # Safety
/// `plants` holds `n_plants` live plant pointers; `inputs` holds `n_inputs` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_batch_step(
    client: *mut attitude_client,
    plants: *const *mut attitude_plant,
    n_plants: usize,
    inputs: *const f64,
    n_inputs: usize,
    h_s: f64,
    err: *mut attitude_error,
) -> c_int {
    guarded(err, || {
        require!(
            err,
            !client.is_null() && !plants.is_null() && n_plants > 0,
            "The client or the plants are NULL, or there are none"
        );
        let Some(u) = inputs_slice(inputs, n_inputs) else {
            return fill(
                err,
                ATTITUDE_ERROR_ARGUMENT,
                format_args!("The inputs are NULL but their count is {n_inputs}"),
            );
        };
        // SAFETY: the caller passes n_plants live, distinct plant pointers.
        let ptrs = unsafe { std::slice::from_raw_parts(plants, n_plants) };
        require!(err, ptrs.iter().all(|p| !p.is_null()), "A plant of the batch is NULL");
        let mut handles: Vec<&mut PlantHandle> = ptrs.iter().map(|p| unsafe { &mut (**p).plant }).collect();
        let mut split: Vec<&[f64]> = Vec::new();
        if !u.is_empty() {
            let mut at = 0;
            for h in &handles {
                let n = h.layout().n_inputs();
                require!(err, at + n <= u.len(), "The batch's plants take more than the {n_inputs} inputs given");
                split.push(&u[at..at + n]);
                at += n;
            }
            require!(err, at == u.len(), "The batch's plants take {at} inputs but {n_inputs} were given");
        }
        let c = unsafe { &mut *client };
        match c.client.batch_step(&mut handles, &split, h_s) {
            Ok(()) => 0,
            Err(e) => request_error(err, &e),
        }
    })
}

/// Sends a step-service request as it is and copies the response (for tools and
/// tests that send malformed requests); nonzero only for transport failures.
///
/// # Safety
/// Pointers are live; `request` and `response` are the wire structs of the header.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_client_raw_step(
    client: *mut attitude_client,
    request: *const StepRequest,
    response: *mut StepResponse,
    err: *mut attitude_error,
) -> c_int {
    guarded(err, || {
        require!(err, !client.is_null() && !request.is_null() && !response.is_null(), "A pointer is NULL");
        let c = unsafe { &mut *client };
        match c.client.raw_step(unsafe { &*request }) {
            Ok(r) => {
                unsafe { *response = r };
                0
            }
            Err(e) => request_error(err, &RequestError::Transport(e)),
        }
    })
}

/// As `attitude_client_raw_step`, on the control service.
///
/// # Safety
/// Pointers are live; `request` and `response` are the wire structs of the header.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_client_raw_control(
    client: *mut attitude_client,
    request: *const ControlRequest,
    response: *mut ControlResponse,
    err: *mut attitude_error,
) -> c_int {
    guarded(err, || {
        require!(err, !client.is_null() && !request.is_null() && !response.is_null(), "A pointer is NULL");
        let c = unsafe { &mut *client };
        match c.client.raw_control(unsafe { &*request }) {
            Ok(r) => {
                unsafe { std::ptr::copy_nonoverlapping(r, response, 1) };
                0
            }
            Err(e) => request_error(err, &RequestError::Transport(e)),
        }
    })
}

/// The name of a status code ("Ok", "UnknownPlant", "ATTITUDE_ERROR_DEADLINE", ...).
#[unsafe(no_mangle)]
pub extern "C" fn attitude_status_name(status: c_int) -> *const c_char {
    let name: &'static CStr = match status {
        ATTITUDE_ERROR_ARGUMENT => c"ATTITUDE_ERROR_ARGUMENT",
        ATTITUDE_ERROR_DEADLINE => c"ATTITUDE_ERROR_DEADLINE",
        ATTITUDE_ERROR_SERVER_GONE => c"ATTITUDE_ERROR_SERVER_GONE",
        ATTITUDE_ERROR_TRANSPORT => c"ATTITUDE_ERROR_TRANSPORT",
        ATTITUDE_ERROR_CONNECT => c"ATTITUDE_ERROR_CONNECT",
        ATTITUDE_ERROR_PANIC => c"ATTITUDE_ERROR_PANIC",
        s => match u32::try_from(s).ok().and_then(crate::payload::Status::from_code) {
            Some(st) => STATUS_NAMES[st as usize],
            None => c"unknown status",
        },
    };
    name.as_ptr()
}

const STATUS_NAMES: [&CStr; 15] = [
    c"Ok",
    c"WrongVersion",
    c"UnknownKind",
    c"UnknownModel",
    c"UnknownPlant",
    c"InvalidArgument",
    c"UnknownVariable",
    c"InvalidParameters",
    c"InvalidState",
    c"StepFailed",
    c"TooManyPlants",
    c"ModelTooLarge",
    c"Internal",
    c"TooMuchWork",
    c"InvalidSnapshot",
];
