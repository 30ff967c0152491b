//! The C functions of FMI 2.0 and 3.0 co-simulation an importer calls, loaded from
//! the FMU's binary, and one instance of either standard behind one interface.

#![allow(non_camel_case_types)]

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::Mutex;

use super::FmuError;
use super::description::{FmiVersion, ValueType};

type Status = c_int;
const OK: Status = 0;
const WARNING: Status = 1;

/// The messages an instance logged, kept for the sentence of its next failure.
#[derive(Debug, Default)]
pub struct Messages(Mutex<String>);

impl Messages {
    fn record(&self, category: *const c_char, message: *const c_char) {
        // SAFETY: both are NULL or NUL-terminated strings the FMU (or the shim) passes.
        let text = |p: *const c_char| unsafe { (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy()) };
        let mut last = self.0.lock().unwrap_or_else(|p| p.into_inner());
        *last = match (text(category), text(message)) {
            (Some(c), Some(m)) if !c.is_empty() => format!("{m} ({c})"),
            (_, Some(m)) => m.into_owned(),
            _ => String::new(),
        };
    }

    /// The last message, taken.
    fn take(&self) -> String {
        std::mem::take(&mut *self.0.lock().unwrap_or_else(|p| p.into_inner()))
    }
}

/// What the C shim (logger.c) calls with each FMI 2.0 message, formatted.
///
/// # Safety
/// `environment` is the `Messages` this importer passed at instantiation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn attitude_campaign_fmi2_message(
    environment: *mut c_void,
    _status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if let Some(messages) = unsafe { (environment as *const Messages).as_ref() } {
        messages.record(category, message);
    }
}

/// FMI 3.0's logger, which is not variadic.
unsafe extern "C" fn fmi3_log_message(
    environment: *mut c_void,
    _status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if let Some(messages) = unsafe { (environment as *const Messages).as_ref() } {
        messages.record(category, message);
    }
}

unsafe extern "C" {
    /// logger.c: formats and forwards to [`attitude_campaign_fmi2_message`].
    fn attitude_campaign_fmi2_logger(
        environment: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

#[repr(C)]
pub(crate) struct Fmi2Callbacks {
    logger: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...),
    allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    component_environment: *mut c_void,
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    unsafe { libc::calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut c_void) {
    unsafe { libc::free(p) }
}

type Instance = *mut c_void;
type Fmi2Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Fmi2Callbacks,
    c_int,
    c_int,
) -> Instance;
type Fmi2Setup = unsafe extern "C" fn(Instance, c_int, f64, f64, c_int, f64) -> Status;
type Call = unsafe extern "C" fn(Instance) -> Status;
type Free = unsafe extern "C" fn(Instance);
type SetF64 = unsafe extern "C" fn(Instance, *const u32, usize, *const f64) -> Status;
type GetF64 = unsafe extern "C" fn(Instance, *const u32, usize, *mut f64) -> Status;
type SetI32 = unsafe extern "C" fn(Instance, *const u32, usize, *const c_int) -> Status;
type Fmi2DoStep = unsafe extern "C" fn(Instance, f64, f64, c_int) -> Status;
type Fmi3Instantiate = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    *mut c_void,
    unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char),
    *const c_void,
) -> Instance;
type Fmi3EnterInit = unsafe extern "C" fn(Instance, bool, f64, f64, bool, f64) -> Status;
type Fmi3SetF64 = unsafe extern "C" fn(Instance, *const u32, usize, *const f64, usize) -> Status;
type Fmi3GetF64 = unsafe extern "C" fn(Instance, *const u32, usize, *mut f64, usize) -> Status;
type Fmi3SetI32 = unsafe extern "C" fn(Instance, *const u32, usize, *const i32, usize) -> Status;
type Fmi3SetBool = unsafe extern "C" fn(Instance, *const u32, usize, *const bool, usize) -> Status;
type Fmi3DoStep = unsafe extern "C" fn(Instance, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> Status;

/// The functions of one standard, loaded from the binary.
#[derive(Clone, Copy)]
pub(crate) enum Functions {
    /// FMI 2.0 co-simulation.
    Fmi2 {
        instantiate: Fmi2Instantiate,
        setup: Fmi2Setup,
        enter_init: Call,
        exit_init: Call,
        terminate: Call,
        free: Free,
        set_real: SetF64,
        get_real: GetF64,
        set_integer: SetI32,
        set_boolean: SetI32,
        do_step: Fmi2DoStep,
    },
    /// FMI 3.0 co-simulation.
    Fmi3 {
        instantiate: Fmi3Instantiate,
        enter_init: Fmi3EnterInit,
        exit_init: Call,
        terminate: Call,
        free: Free,
        set_float64: Fmi3SetF64,
        get_float64: Fmi3GetF64,
        set_int32: Fmi3SetI32,
        set_boolean: Fmi3SetBool,
        do_step: Fmi3DoStep,
    },
}

fn symbol<T: Copy>(library: &libloading::Library, name: &str) -> Result<T, FmuError> {
    // SAFETY: the type is the standard's C signature of the function called `name`.
    unsafe { library.get::<T>(name.as_bytes()) }
        .map(|s| *s)
        .map_err(|e| FmuError::Binary(format!("it has no function {name}: {e}")))
}

impl Functions {
    /// The co-simulation functions of `version` from `library`.
    pub(crate) fn load(library: &libloading::Library, version: FmiVersion) -> Result<Functions, FmuError> {
        let l = library;
        Ok(match version {
            FmiVersion::Fmi2 => Functions::Fmi2 {
                instantiate: symbol(l, "fmi2Instantiate")?,
                setup: symbol(l, "fmi2SetupExperiment")?,
                enter_init: symbol(l, "fmi2EnterInitializationMode")?,
                exit_init: symbol(l, "fmi2ExitInitializationMode")?,
                terminate: symbol(l, "fmi2Terminate")?,
                free: symbol(l, "fmi2FreeInstance")?,
                set_real: symbol(l, "fmi2SetReal")?,
                get_real: symbol(l, "fmi2GetReal")?,
                set_integer: symbol(l, "fmi2SetInteger")?,
                set_boolean: symbol(l, "fmi2SetBoolean")?,
                do_step: symbol(l, "fmi2DoStep")?,
            },
            FmiVersion::Fmi3 => Functions::Fmi3 {
                instantiate: symbol(l, "fmi3InstantiateCoSimulation")?,
                enter_init: symbol(l, "fmi3EnterInitializationMode")?,
                exit_init: symbol(l, "fmi3ExitInitializationMode")?,
                terminate: symbol(l, "fmi3Terminate")?,
                free: symbol(l, "fmi3FreeInstance")?,
                set_float64: symbol(l, "fmi3SetFloat64")?,
                get_float64: symbol(l, "fmi3GetFloat64")?,
                set_int32: symbol(l, "fmi3SetInt32")?,
                set_boolean: symbol(l, "fmi3SetBoolean")?,
                do_step: symbol(l, "fmi3DoStep")?,
            },
        })
    }
}

/// One co-simulation instance, freed when dropped.
pub struct FmuInstance {
    functions: Functions,
    instance: Instance,
    /// Boxed so that its address, the instance's environment, stays put.
    messages: Box<Messages>,
    initialised: bool,
}

// SAFETY: an instance is used from one thread at a time (it is moved, never shared),
// which FMI allows for every instance.
unsafe impl Send for FmuInstance {}

impl FmuInstance {
    /// Instantiates the FMU for co-simulation; `resources` is the extracted
    /// `resources/` folder.
    pub(crate) fn instantiate(
        functions: Functions,
        token: &str,
        resources: &std::path::Path,
        name: &str,
    ) -> Result<FmuInstance, FmuError> {
        let c = |s: &str| CString::new(s).map_err(|_| FmuError::Description(format!("{s:?} holds a NUL")));
        let (name, token) = (c(name)?, c(token)?);
        let messages = Box::new(Messages::default());
        let environment = &*messages as *const Messages as *mut c_void;
        let instance = match functions {
            Functions::Fmi2 { instantiate, .. } => {
                let uri = c(&format!("file://{}", resources.display()))?;
                let callbacks = Fmi2Callbacks {
                    logger: attitude_campaign_fmi2_logger,
                    allocate_memory: allocate,
                    free_memory: free,
                    step_finished: std::ptr::null(),
                    component_environment: environment,
                };
                // fmi2Instantiate copies what it keeps of the callbacks (the standard
                // lets the importer free them after the call); the environment stays.
                unsafe { instantiate(name.as_ptr(), 1, token.as_ptr(), uri.as_ptr(), &callbacks, 0, 0) }
            }
            Functions::Fmi3 { instantiate, .. } => {
                let path = c(&format!("{}/", resources.display()))?;
                unsafe {
                    instantiate(
                        name.as_ptr(),
                        token.as_ptr(),
                        path.as_ptr(),
                        false,
                        false,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        environment,
                        fmi3_log_message,
                        std::ptr::null(),
                    )
                }
            }
        };
        if instance.is_null() {
            return Err(FmuError::Call(format!("instantiation failed: {}", messages.take())));
        }
        Ok(FmuInstance {
            functions,
            instance,
            messages,
            initialised: false,
        })
    }

    fn check(&self, what: &str, status: Status) -> Result<(), FmuError> {
        if status == OK || status == WARNING {
            Ok(())
        } else {
            let said = self.messages.take();
            let why = if said.is_empty() {
                format!("status {status}")
            } else {
                said
            };
            Err(FmuError::Call(format!("{what} failed: {why}")))
        }
    }

    /// Sets variables of type `ty` by value reference.
    pub fn set(&mut self, ty: ValueType, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        let n = vrs.len();
        let status = match (self.functions, ty) {
            (Functions::Fmi2 { set_real, .. }, ValueType::Real) => unsafe {
                set_real(self.instance, vrs.as_ptr(), n, values.as_ptr())
            },
            (
                Functions::Fmi2 {
                    set_integer,
                    set_boolean,
                    ..
                },
                _,
            ) => {
                let ints: Vec<c_int> = values.iter().map(|v| *v as c_int).collect();
                let f = if ty == ValueType::Integer {
                    set_integer
                } else {
                    set_boolean
                };
                unsafe { f(self.instance, vrs.as_ptr(), n, ints.as_ptr()) }
            }
            (Functions::Fmi3 { set_float64, .. }, ValueType::Real) => unsafe {
                set_float64(self.instance, vrs.as_ptr(), n, values.as_ptr(), n)
            },
            (Functions::Fmi3 { set_int32, .. }, ValueType::Integer) => {
                let ints: Vec<i32> = values.iter().map(|v| *v as i32).collect();
                unsafe { set_int32(self.instance, vrs.as_ptr(), n, ints.as_ptr(), n) }
            }
            (Functions::Fmi3 { set_boolean, .. }, ValueType::Boolean) => {
                let bools: Vec<bool> = values.iter().map(|v| *v != 0.0).collect();
                unsafe { set_boolean(self.instance, vrs.as_ptr(), n, bools.as_ptr(), n) }
            }
        };
        self.check("setting values", status)
    }

    /// Gets Real (Float64) variables by value reference.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmuError> {
        let n = vrs.len();
        let status = match self.functions {
            Functions::Fmi2 { get_real, .. } => unsafe {
                get_real(self.instance, vrs.as_ptr(), n, values.as_mut_ptr())
            },
            Functions::Fmi3 { get_float64, .. } => unsafe {
                get_float64(self.instance, vrs.as_ptr(), n, values.as_mut_ptr(), n)
            },
        };
        self.check("getting values", status)
    }

    /// Enters and leaves initialization mode, from `start` to `stop` \[s\] (values
    /// set before this are the instance's parameters and start values).
    pub fn initialise(&mut self, start: f64, stop: f64) -> Result<(), FmuError> {
        match self.functions {
            Functions::Fmi2 {
                setup,
                enter_init,
                exit_init,
                ..
            } => {
                self.check("fmi2SetupExperiment", unsafe {
                    setup(self.instance, 0, 0.0, start, 1, stop)
                })?;
                self.check("fmi2EnterInitializationMode", unsafe { enter_init(self.instance) })?;
                self.check("fmi2ExitInitializationMode", unsafe { exit_init(self.instance) })?;
            }
            Functions::Fmi3 {
                enter_init, exit_init, ..
            } => {
                self.check("fmi3EnterInitializationMode", unsafe {
                    enter_init(self.instance, false, 0.0, start, true, stop)
                })?;
                self.check("fmi3ExitInitializationMode", unsafe { exit_init(self.instance) })?;
            }
        }
        self.initialised = true;
        Ok(())
    }

    /// One communication step from `time` by `h` \[s\].
    pub fn do_step(&mut self, time: f64, h: f64) -> Result<(), FmuError> {
        let status = match self.functions {
            Functions::Fmi2 { do_step, .. } => unsafe { do_step(self.instance, time, h, 1) },
            Functions::Fmi3 { do_step, .. } => {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
                unsafe {
                    do_step(
                        self.instance,
                        time,
                        h,
                        true,
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    )
                }
            }
        };
        self.check("the step", status)
    }
}

impl Drop for FmuInstance {
    fn drop(&mut self) {
        let (terminate, free) = match self.functions {
            Functions::Fmi2 { terminate, free, .. } | Functions::Fmi3 { terminate, free, .. } => (terminate, free),
        };
        // SAFETY: the instance is live; after free it is never used again.
        unsafe {
            if self.initialised {
                terminate(self.instance);
            }
            free(self.instance);
        }
    }
}
