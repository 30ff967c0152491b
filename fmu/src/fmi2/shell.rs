//! FMI 2.0 as the generic layer sees it ([`crate::standard`]): its [`Standard`]
//! implementation, and the instance type behind an `fmi2Component`.

use attitude::model::VariableType;

use super::legality::{RESTORABLE, State, settable_in};
use super::types::fmi2Status;
use crate::instance::Instance;
use crate::interface::Interface;
use crate::standard::{self, Mask, Names, Standard};
use crate::variables::Slot;

/// FMI 2.0.
#[derive(Debug, Clone, Copy)]
pub struct Fmi2;

/// An FMI 2.0 instance: the shared instance and the state machine around it.
pub type Component = standard::Component<Fmi2>;

impl Standard for Fmi2 {
    type State = State;
    type Status = fmi2Status;
    const VERSION: u32 = 2;
    const WITH_TIME: bool = false;
    const NAMES: Names = Names::new("FMUstate", "GUID");
    const RESTORABLE: Mask = RESTORABLE;

    fn settable_in(slot: Slot) -> Mask {
        settable_in(slot)
    }

    fn never_allowed(name: &str, interface: Interface) -> String {
        let other = match interface {
            Interface::ModelExchange => "Co-Simulation",
            Interface::CoSimulation => "Model Exchange",
        };
        format!("{name} is a {other} function and this instance is {interface:?}")
    }

    fn type_phrase(ty: VariableType) -> String {
        ty.name().to_string()
    }

    fn created(function: &str, instance: &Instance) -> String {
        format!(
            "{function}: {:?} instance of {} created; resources at {:?}",
            instance.interface,
            instance.description().name,
            instance.resources()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::co_simulation::fmi2DoStep;
    use crate::fmi2::common::{fmi2FreeInstance, fmi2GetReal};
    use crate::fmi2::legality::Function;
    use crate::fmi2::types::fmi2Component;
    use crate::log::Logger;
    use crate::standard::shell::call;
    use crate::status::Status;
    use crate::variables::Layout;

    fn component() -> fmi2Component {
        let entry = &attitude::models::CATALOG[0];
        let layout = Layout {
            description: entry.description,
            with_time: false,
        };
        let inst = Instance::new(
            entry,
            layout,
            crate::guid::guid(entry.description),
            Interface::CoSimulation,
            Logger::silent(),
            None,
        )
        .unwrap();
        Box::into_raw(Box::new(Component {
            state: State::StepComplete,
            function: "",
            instance: inst,
        }))
        .cast()
    }

    #[test]
    fn a_panic_becomes_fatal_and_nothing_is_accepted_after_it() {
        let c = component();
        let status = unsafe { call(c, Function::DoStep, |_| panic!("boom")) };
        assert_eq!(status, fmi2Status::fmi2Fatal);
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::Fatal);
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.01, 0) }, fmi2Status::fmi2Error);
        let vr = [0u32];
        let mut v = [0.0];
        assert_eq!(
            unsafe { fmi2GetReal(c, vr.as_ptr(), 1, v.as_mut_ptr()) },
            fmi2Status::fmi2Error
        );
        // The standard's table allows nothing in the fatal state, not even freeing:
        // the instance is left as it is (and reclaimed here by the test itself).
        unsafe { fmi2FreeInstance(c) };
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::Fatal);
        drop(unsafe { Box::from_raw(c.cast::<Component>()) });
    }

    #[test]
    fn a_null_instance_is_an_error_not_a_crash() {
        let status = unsafe { call(std::ptr::null_mut(), Function::DoStep, |_| Ok(Status::Ok)) };
        assert_eq!(status, fmi2Status::fmi2Error);
    }

    #[test]
    fn an_error_moves_to_the_error_state_and_a_discard_does_not() {
        let c = component();
        let s = unsafe {
            call(c, Function::DoStep, |_| {
                Err(crate::status::Failure::discard("not taken"))
            })
        };
        assert_eq!(s, fmi2Status::fmi2Discard);
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::StepComplete);
        let s = unsafe { call(c, Function::DoStep, |_| Err("bad argument".into())) };
        assert_eq!(s, fmi2Status::fmi2Error);
        assert_eq!(unsafe { &*c.cast::<Component>() }.state, State::Error);
        unsafe { fmi2FreeInstance(c) };
    }
}
