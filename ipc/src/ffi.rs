#![allow(non_camel_case_types)]
// Errors carry the server's sentence inline (Copy, no heap); see client.rs.
#![allow(clippy::result_large_err)]
//! The C ABI of the Rust client (`libattitude_ipc.so`), declared in
//! `include/attitude_plant.h` and wrapped for C++ in `include/attitude_plant.hpp`.
//!
//! Every function is a thin shell: it checks its pointers, catches panics (a panic
//! crossing the C ABI would abort the host), calls [`PlantClient`] and maps the
//! outcome to an `int` status: 0 for success, a server [`Status`](crate::payload::Status) code (1..=17) for a
//! refusal, or one of the client-side codes below. Whenever it returns nonzero and
//! `err` is not NULL, `err` holds the status and one sentence.
//!
//! Objects are opaque: an `attitude_client` (a connection) and an `attitude_plant` (a
//! plant on the server, with its layout and latest outputs). Each is used by one
//! thread at a time: a call that finds its object in use by another thread returns
//! `ATTITUDE_ERROR_ARGUMENT` at once (a flag claimed for the call's duration) instead
//! of racing on it. A call on an object that was freed, and a second free, return
//! `ATTITUDE_ERROR_ARGUMENT` with a sentence saying so, for the last 4096 freed
//! objects of each kind (`ffi/objects.rs`); on an object freed longer ago, or a pointer
//! that never was one, a call is undefined, as after `free` in C. Counts are checked
//! against the protocol's limits before any buffer is read. Strings passed in are
//! NUL-terminated UTF-8; strings returned live as long as their object.

mod objects;

use std::collections::VecDeque;
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::time::Duration;

pub use objects::{Kind, Misuse, Object, QUARANTINE};

use crate::client::{ClientOptions, PlantClient, PlantHandle, PlantSpec, Snapshot};
use crate::client_error::{RequestError, TransportError};
use crate::message::write_sentence;
use crate::payload::{
    ControlRequest, ControlResponse, MAX_BATCH, MAX_BULK_VALUES, MAX_INPUTS, MAX_OVERRIDES, MESSAGE_LEN, StepRequest,
    StepResponse,
};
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
    /// The status: 0, a server status (1..=17) or an `ATTITUDE_ERROR_*` code.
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
    /// Deadline of one request \[s\] (> 0).
    pub deadline_s: f64,
    /// How long to wait for the server at connect \[s\].
    pub connect_timeout_s: f64,
    /// 0 busy-poll, 1 blocking, 2 hybrid.
    pub wait_mode: c_int,
    /// Hybrid: spin before blocking \[s\].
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

/// A connection to a plant server (C: `attitude_client`).
pub struct ClientObject(PlantClient);

/// A plant on the server, with its names as C strings (C: `attitude_plant`).
pub struct PlantObject {
    plant: PlantHandle,
    names: Vec<CString>,
}

/// The C type `attitude_client`.
pub type attitude_client = Object<ClientObject>;
/// The C type `attitude_plant`.
pub type attitude_plant = Object<PlantObject>;

static FREED_CLIENTS: Mutex<VecDeque<usize>> = Mutex::new(VecDeque::new());
static FREED_PLANTS: Mutex<VecDeque<usize>> = Mutex::new(VecDeque::new());

impl Kind for ClientObject {
    const LIVE: u64 = 0x6174_745f_636c_6e74;
    const NAME: &'static str = "client";
    const FREE: &'static str = "attitude_client_free";
    fn quarantine() -> &'static Mutex<VecDeque<usize>> {
        &FREED_CLIENTS
    }
}

impl Kind for PlantObject {
    const LIVE: u64 = 0x6174_745f_706c_6e74;
    const NAME: &'static str = "plant";
    const FREE: &'static str = "attitude_plant_free";
    fn quarantine() -> &'static Mutex<VecDeque<usize>> {
        &FREED_PLANTS
    }
}

/// Runs `f` on the plant object behind `p` while claiming it; `None` for NULL, a
/// freed plant or one in use by another thread.
fn with_plant<T>(p: *const attitude_plant, f: impl FnOnce(&PlantHandle, &[CString]) -> T) -> Option<T> {
    // SAFETY: the caller passes NULL, a plant, or a plant freed lately.
    let (_claim, o) = unsafe { Object::claim(p) }.ok()?;
    Some(f(&o.plant, &o.names))
}

/// Refuses a call on an object of kind `K` that cannot be used, with its sentence.
fn misuse<K: Kind>(err: *mut attitude_error, why: Misuse) -> c_int {
    fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{}", why.sentence::<K>()))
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
        RequestError::Count { .. } | RequestError::NameTooLong { .. } | RequestError::OtherModel { .. } => {
            ATTITUDE_ERROR_ARGUMENT
        }
        RequestError::Transport(TransportError::Deadline { .. }) => ATTITUDE_ERROR_DEADLINE,
        RequestError::Transport(TransportError::ServerGone | TransportError::NoServer) => ATTITUDE_ERROR_SERVER_GONE,
        RequestError::Transport(_) => ATTITUDE_ERROR_TRANSPORT,
    };
    match e {
        RequestError::Rejected(r) => fill(err, status, format_args!("{}", r.message())),
        _ => fill(err, status, format_args!("{e}")),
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
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| format!("{what} is not valid UTF-8"))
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

/// The service and the client options `options` (NULL: the defaults) gives, or why not.
///
/// # Safety
/// `options` is NULL or valid, its strings NULL or NUL-terminated.
unsafe fn read_options(options: *const attitude_client_options) -> Result<(String, ClientOptions), String> {
    let mut o = ClientOptions::default();
    let mut service = crate::service::DEFAULT_SERVICE.to_string();
    // SAFETY: the caller passes NULL or a valid struct.
    let Some(c) = (unsafe { options.as_ref() }) else {
        return Ok((service, o));
    };
    if !c.service.is_null() {
        service = unsafe { text(c.service, "The service name") }?.to_string();
    }
    if !c.iox2_prefix.is_null() {
        o.iox2_prefix = Some(unsafe { text(c.iox2_prefix, "The iceoryx2 prefix") }?.to_string());
    }
    let seconds = |what: &str, v: f64, zero_ok: bool| match Duration::try_from_secs_f64(v) {
        Ok(d) if zero_ok || !d.is_zero() => Ok(d),
        _ => Err(format!(
            "The {what} must be {} and at most 1e19 seconds but is {}",
            if zero_ok { "at least 0" } else { "more than 0" },
            attitude::format::Short(v)
        )),
    };
    o.deadline = seconds("deadline", c.deadline_s, false)?;
    o.connect_timeout = seconds("connect timeout", c.connect_timeout_s, true)?;
    o.spin = seconds("spin", c.spin_s, true)?;
    o.wait = match c.wait_mode {
        0 => WaitMode::BusyPoll,
        1 => WaitMode::Blocking,
        2 => WaitMode::Hybrid,
        m => return Err(format!("The wait mode {m} is not 0, 1 or 2")),
    };
    Ok((service, o))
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
        // SAFETY: the caller passes NULL or a valid struct.
        let (service, o) = match unsafe { read_options(options) } {
            Ok(read) => read,
            Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
        };
        match PlantClient::connect_with(&service, o) {
            Ok(client) => {
                // SAFETY: checked non-NULL above.
                unsafe { *out = Object::into_raw(ClientObject(client)) };
                0
            }
            Err(e) => fill(err, ATTITUDE_ERROR_CONNECT, format_args!("{e}")),
        }
    })
}

/// Closes a connection (NULL is ignored). The server destroys the plants it held.
/// Returns 0, or `ATTITUDE_ERROR_ARGUMENT` for a client that was freed already (a
/// double free, detected for the last 4096 freed), one in use by another thread
/// (left alone), or a pointer that is not a client.
///
/// # Safety
/// `client` is NULL or from `attitude_client_connect`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_client_free(client: *mut attitude_client) -> c_int {
    // SAFETY: the caller passes NULL, a client, or one freed lately.
    match unsafe { Object::free(client) } {
        Ok(()) => 0,
        Err(_) => ATTITUDE_ERROR_ARGUMENT,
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
        require!(
            err,
            !client.is_null() && !out.is_null(),
            "The client or the output pointer is NULL"
        );
        require!(
            err,
            n_overrides == 0 || !overrides.is_null(),
            "The overrides are NULL but their count is {n_overrides}"
        );
        require!(
            err,
            n_overrides <= MAX_OVERRIDES,
            "The request carries at most {MAX_OVERRIDES} overrides but their count is {n_overrides}"
        );
        // SAFETY: checked non-NULL.
        unsafe { *out = std::ptr::null_mut() };
        // SAFETY: the caller passes a client, or one freed lately.
        let (_claim, c) = match unsafe { Object::claim(client) } {
            Ok(claimed) => claimed,
            Err(why) => return misuse::<ClientObject>(err, why),
        };
        // SAFETY: the caller passes a NUL-terminated model name and n_overrides values.
        let spec = match unsafe { plant_spec(model, overrides, n_overrides, rtol) } {
            Ok(spec) => spec,
            Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
        };
        match c.0.create_plant(&spec) {
            Ok(plant) => {
                // SAFETY: checked non-NULL above.
                unsafe { *out = Object::into_raw(plant_object(plant)) };
                0
            }
            Err(e) => request_error(err, &e),
        }
    })
}

/// Drives a plant another client created, from its `handle` and `model` name: an
/// `attitude campaign` hands its external controller process both (`{plant}` and
/// `{model}`, or `ATTITUDE_PLANT` and `ATTITUDE_MODEL`). The layout comes from the
/// server (one Describe request per variable), the time and outputs from a
/// GetOutputs request; `attitude_plant_start_values` are the model's, not the
/// values the plant was created with. On success `*out` owns the plant object (free
/// it with `attitude_plant_free`). A server answers a handle of another client's
/// plant as one of no plant (`ATTITUDE_STATUS_UNKNOWN_PLANT`).
///
/// # Safety
/// Pointers are valid or NULL as documented; `model` is NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_attach(
    client: *mut attitude_client,
    handle: u64,
    model: *const c_char,
    out: *mut *mut attitude_plant,
    err: *mut attitude_error,
) -> c_int {
    guarded(err, || {
        require!(
            err,
            !client.is_null() && !out.is_null(),
            "The client or the output pointer is NULL"
        );
        // SAFETY: checked non-NULL.
        unsafe { *out = std::ptr::null_mut() };
        // SAFETY: the caller passes a client, or one freed lately.
        let (_claim, c) = match unsafe { Object::claim(client) } {
            Ok(claimed) => claimed,
            Err(why) => return misuse::<ClientObject>(err, why),
        };
        // SAFETY: the caller passes a NUL-terminated model name.
        let model = match unsafe { text(model, "The model name") } {
            Ok(model) => model,
            Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
        };
        match c.0.attach(handle, model) {
            Ok(plant) => {
                // SAFETY: checked non-NULL above.
                unsafe { *out = Object::into_raw(plant_object(plant)) };
                0
            }
            Err(e) => request_error(err, &e),
        }
    })
}

/// What a create request of `model` with `overrides[..n_overrides]` and `rtol` (0:
/// the model's) carries, or why the arguments cannot be one.
///
/// # Safety
/// `model` is NULL or NUL-terminated; `overrides` holds `n_overrides` values whose
/// names are NULL or NUL-terminated.
unsafe fn plant_spec<'a>(
    model: *const c_char,
    overrides: *const attitude_named_value,
    n_overrides: usize,
    rtol: f64,
) -> Result<PlantSpec<'a>, String> {
    let mut spec = PlantSpec::model(unsafe { text(model, "The model name") }?);
    spec.rtol = (rtol != 0.0).then_some(rtol);
    let given = if n_overrides == 0 {
        &[][..]
    } else {
        // SAFETY: the caller passes n_overrides values (checked non-NULL and bounded).
        unsafe { std::slice::from_raw_parts(overrides, n_overrides) }
    };
    for (i, o) in given.iter().enumerate() {
        let name = unsafe { text(o.name, "An override's name") }.map_err(|e| format!("{e} (override {i})"))?;
        spec.overrides.push((name, o.value));
    }
    Ok(spec)
}

/// The contents of a new plant object: the handle and its names as C strings.
fn plant_object(plant: PlantHandle) -> PlantObject {
    let names = plant
        .layout()
        .names()
        .iter()
        .map(|n| CString::new(n.as_str()).unwrap_or_default())
        .collect();
    PlantObject { plant, names }
}

/// Frees a plant object (NULL is ignored). It does not destroy the plant on the
/// server: call `attitude_plant_destroy` first, or let the connection's end do it.
/// Returns as `attitude_client_free`.
///
/// # Safety
/// `plant` is NULL or from `attitude_plant_create`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_plant_free(plant: *mut attitude_plant) -> c_int {
    // SAFETY: the caller passes NULL, a plant, or one freed lately.
    match unsafe { Object::free(plant) } {
        Ok(()) => 0,
        Err(_) => ATTITUDE_ERROR_ARGUMENT,
    }
}

/// Counts of the plant's model: `group` 0 parameters, 1 inputs, 2 states, 3
/// calculated outputs, 4 all outputs of a step (states then calculated), 5 all
/// variables. 0 for NULL or another group.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_count(plant: *const attitude_plant, group: c_int) -> usize {
    with_plant(plant, |p, _| {
        let l = p.layout();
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
    .unwrap_or(0)
}

/// The name of variable `index` in layout order (parameters, inputs, states,
/// outputs), or NULL past the end.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_variable_name(plant: *const attitude_plant, index: usize) -> *const c_char {
    with_plant(plant, |_, names| names.get(index).map(|n| n.as_ptr()))
        .flatten()
        .unwrap_or(std::ptr::null())
}

/// The type of variable `index` in layout order (`ATTITUDE_VARIABLE_*`), or -1.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_variable_type(plant: *const attitude_plant, index: usize) -> c_int {
    with_plant(plant, |p, _| p.layout().types().get(index).map(|t| c_int::from(*t)))
        .flatten()
        .unwrap_or(-1)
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
    let Ok(name) = (unsafe { text(name, "name") }) else {
        return -1;
    };
    let found = with_plant(plant, |p, _| {
        let l = p.layout();
        match group {
            0 => l.parameter_index(name),
            1 => l.input_index(name),
            4 => l.output_index(name),
            _ => None,
        }
    });
    found.flatten().map_or(-1, |i| i as c_int)
}

/// The latest outputs (states, then calculated outputs; `attitude_plant_count(p, 4)`
/// of them), valid until the next request on this plant; NULL for NULL.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_outputs(plant: *const attitude_plant) -> *const f64 {
    with_plant(plant, |p, _| p.outputs().as_ptr()).unwrap_or(std::ptr::null())
}

/// Every variable's value at creation (or the last reset), in layout order.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_start_values(plant: *const attitude_plant) -> *const f64 {
    with_plant(plant, |p, _| p.start_values().as_ptr()).unwrap_or(std::ptr::null())
}

/// The plant time of the latest outputs \[s\]; NaN for NULL.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_time(plant: *const attitude_plant) -> f64 {
    with_plant(plant, |p, _| p.time_s()).unwrap_or(f64::NAN)
}

/// The plant's handle on its server (what another client attaches with, see
/// `attitude_plant_attach`); 0, which no plant has, for NULL.
#[unsafe(no_mangle)]
pub extern "C" fn attitude_plant_handle(plant: *const attitude_plant) -> u64 {
    with_plant(plant, |p, _| p.handle()).unwrap_or(0)
}

fn with_both(
    client: *mut attitude_client,
    plant: *mut attitude_plant,
    err: *mut attitude_error,
    f: impl FnOnce(&mut PlantClient, &mut PlantHandle) -> Result<(), RequestError>,
) -> c_int {
    guarded(err, || {
        require!(
            err,
            !client.is_null() && !plant.is_null(),
            "The client or the plant is NULL"
        );
        // SAFETY: the caller passes objects, or ones freed lately.
        let (_client, c) = match unsafe { Object::claim(client) } {
            Ok(claimed) => claimed,
            Err(why) => return misuse::<ClientObject>(err, why),
        };
        // SAFETY: as above.
        let (_plant, p) = match unsafe { Object::claim(plant) } {
            Ok(claimed) => claimed,
            Err(why) => return misuse::<PlantObject>(err, why),
        };
        match f(&mut c.0, &mut p.plant) {
            Ok(()) => 0,
            Err(e) => request_error(err, &e),
        }
    })
}

/// `n` doubles at `values`, or why not: NULL with a count, or more than `limit`.
/// The count is checked before the memory is touched. `what` is plural ("inputs").
fn doubles<'a>(values: *const f64, n: usize, limit: usize, what: &str) -> Result<&'a [f64], String> {
    if n == 0 {
        Ok(&[])
    } else if n > limit {
        Err(format!("{n} {what} were given but a request carries at most {limit}"))
    } else if values.is_null() {
        Err(format!("The {what} pointer is NULL but {n} {what} were given"))
    } else {
        // SAFETY: the caller passes n readable doubles; n is small (checked above).
        Ok(unsafe { std::slice::from_raw_parts(values, n) })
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
    let u = match doubles(inputs, n_inputs, MAX_INPUTS, "inputs") {
        Ok(u) => u,
        Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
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
        return fill(
            err,
            ATTITUDE_ERROR_ARGUMENT,
            format_args!("The snapshot buffer or its length pointer is NULL"),
        );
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
            format_args!(
                "The snapshot takes {} words but the buffer holds {capacity}",
                s.words.len()
            ),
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
    let w = match doubles(words, n_words, MAX_BULK_VALUES, "snapshot words") {
        Ok(w) => w,
        Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
    };
    with_both(client, plant, err, |c, p| {
        let snapshot = Snapshot {
            model: p.model().to_string(),
            time_s: f64::NAN,
            words: w.to_vec(),
        };
        c.restore(p, &snapshot)
    })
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
        require!(
            err,
            n_plants <= MAX_BATCH,
            "A batch holds at most {MAX_BATCH} plants but {n_plants} were given"
        );
        let u = match doubles(inputs, n_inputs, MAX_BULK_VALUES, "inputs") {
            Ok(u) => u,
            Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
        };
        // SAFETY: the caller passes n_plants plant pointers (n_plants is small).
        let ptrs = unsafe { std::slice::from_raw_parts(plants, n_plants) };
        require!(err, ptrs.iter().all(|p| !p.is_null()), "A plant of the batch is NULL");
        for (k, p) in ptrs.iter().enumerate() {
            require!(
                err,
                !ptrs[..k].contains(p),
                "Plant {k} of the batch is the same object as an earlier one"
            );
        }
        // SAFETY: the caller passes a client, or one freed lately.
        let (_client, c) = match unsafe { Object::claim(client) } {
            Ok(claimed) => claimed,
            Err(why) => return misuse::<ClientObject>(err, why),
        };
        let mut claims = Vec::with_capacity(n_plants);
        let mut handles: Vec<&mut PlantHandle> = Vec::with_capacity(n_plants);
        for p in ptrs {
            // SAFETY: plants, or ones freed lately (the caller's promise); distinct.
            match unsafe { Object::claim(*p) } {
                Ok((claim, o)) => {
                    claims.push(claim);
                    handles.push(&mut o.plant);
                }
                Err(why) => return misuse::<PlantObject>(err, why),
            }
        }
        let split = match split_inputs(&handles, u) {
            Ok(split) => split,
            Err(e) => return fill(err, ATTITUDE_ERROR_ARGUMENT, format_args!("{e}")),
        };
        match c.0.batch_step(&mut handles, &split, h_s) {
            Ok(()) => 0,
            Err(e) => request_error(err, &e),
        }
    })
}

/// The batch's inputs `u` cut into each plant's (none if `u` is empty), or why they
/// are not as many as the plants take.
fn split_inputs<'u>(plants: &[&mut PlantHandle], u: &'u [f64]) -> Result<Vec<&'u [f64]>, String> {
    if u.is_empty() {
        return Ok(Vec::new());
    }
    let mut split = Vec::with_capacity(plants.len());
    let mut at = 0;
    for p in plants {
        let n = p.layout().n_inputs();
        if at + n > u.len() {
            return Err(format!(
                "The batch's plants take more than the {} inputs given",
                u.len()
            ));
        }
        split.push(&u[at..at + n]);
        at += n;
    }
    if at != u.len() {
        return Err(format!(
            "The batch's plants take {at} inputs but {} were given",
            u.len()
        ));
    }
    Ok(split)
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
    // SAFETY: `response` is live (checked non-NULL by raw_exchange).
    raw_exchange(client, request, response, err, |c, q| {
        c.raw_step(q).map(|r| unsafe { *response = r })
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
    // SAFETY: `response` is live (checked non-NULL by raw_exchange).
    raw_exchange(client, request, response, err, |c, q| {
        c.raw_control(q)
            .map(|r| unsafe { std::ptr::copy_nonoverlapping(r, response, 1) })
    })
}

/// A raw exchange: checks the pointers, claims the client, runs `exchange` (which
/// copies the response out) and turns a transport failure into its status.
fn raw_exchange<Q, R>(
    client: *mut attitude_client,
    request: *const Q,
    response: *mut R,
    err: *mut attitude_error,
    exchange: impl FnOnce(&mut PlantClient, &Q) -> Result<(), TransportError>,
) -> c_int {
    guarded(err, || {
        require!(
            err,
            !client.is_null() && !request.is_null() && !response.is_null(),
            "A pointer is NULL"
        );
        // SAFETY: the caller passes a client, or one freed lately.
        let (_claim, c) = match unsafe { Object::claim(client) } {
            Ok(claimed) => claimed,
            Err(why) => return misuse::<ClientObject>(err, why),
        };
        // SAFETY: the caller passes a live request.
        match exchange(&mut c.0, unsafe { &*request }) {
            Ok(()) => 0,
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

const STATUS_NAMES: [&CStr; 18] = [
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
    c"WrongStartTime",
    c"Expired",
    c"PlantBusy",
];
