//! What a simulator's caches and checks still hold for its current point.

/// What is fresh in a simulator: for each cache it keeps and each check it skips,
/// whether that still holds at the current time, state, inputs and parameters.
///
/// The fields change only through the methods named after what happened to the
/// plant (the state was set, a step was taken ...), so each event says once what it
/// makes stale; the queries read the result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Freshness {
    /// f(time, state, inputs) is in the integrator's first stage (first same as last).
    derivative: bool,
    /// Parameters were set but not yet checked and applied to the model's data.
    parameters_pending: bool,
    /// The state was checked and projected since it was last set from outside (a
    /// state the integrator produced needs neither), so a step can skip both.
    state_admitted: bool,
    /// The simulator's raw outputs hold the calculated outputs at the current point.
    outputs: bool,
    /// The outputs were found finite at the end of a step since the time, the state,
    /// an input or a parameter was last set from outside. Until then a step
    /// evaluates them and is refused where one is not finite; after it, a step
    /// leaves them to the read, so a step costs what the integration costs.
    outputs_vetted: bool,
    /// The angle reference holds the outputs last read, so angles unwrap from it.
    angle_reference: bool,
}

impl Freshness {
    /// A simulator just built: its parameters in effect, nothing else known.
    pub(super) const NEW: Freshness = Freshness {
        derivative: false,
        parameters_pending: false,
        state_admitted: false,
        outputs: false,
        outputs_vetted: false,
        angle_reference: false,
    };

    /// The time was set: derivative and outputs are stale, the next step vets the outputs.
    #[inline]
    pub(super) fn time_set(&mut self) {
        self.point_moved();
    }

    /// An input changed: as [`Self::time_set`].
    #[inline]
    pub(super) fn inputs_set(&mut self) {
        self.point_moved();
    }

    /// The state was set from outside: as [`Self::time_set`], and the state must be
    /// checked again and the angles start again in (-pi, pi].
    #[inline]
    pub(super) fn state_set(&mut self) {
        self.state_set_continuously();
        self.angle_reference = false;
    }

    /// The state was set as an integrator moving it continuously does: as
    /// [`Self::state_set`], but the angles continue from the last read.
    #[inline]
    pub(super) fn state_set_continuously(&mut self) {
        self.point_moved();
        self.state_admitted = false;
    }

    /// A parameter changed; it takes effect at [`Self::parameters_applied`].
    #[inline]
    pub(super) fn parameter_set(&mut self) {
        self.parameters_pending = true;
    }

    /// The model's data were derived again from the parameters: everything the
    /// state set makes stale is stale.
    #[inline]
    pub(super) fn parameters_applied(&mut self) {
        self.parameters_pending = false;
        self.state_set();
    }

    /// The integrator was replaced: it holds no derivative.
    #[inline]
    pub(super) fn method_set(&mut self) {
        self.derivative = false;
    }

    /// The state set from outside passed the model's check and was projected onto
    /// its manifold (`projected`: the projection changed it).
    #[inline]
    pub(super) fn state_admitted(&mut self, projected: bool) {
        self.state_admitted = true;
        if projected {
            self.derivative = false;
        }
    }

    /// A step ended at a new point (`projected`: the state was projected there,
    /// which invalidates the derivative the last stage left).
    #[inline]
    pub(super) fn stepped(&mut self, projected: bool) {
        self.derivative = !projected;
        self.outputs = false;
    }

    /// An advance in slices began from the current point (or a paused one was
    /// dropped): the integrator's first stage moves on with it, away from the point.
    #[inline]
    pub(super) fn advance_begun(&mut self) {
        self.derivative = false;
    }

    /// A step failed and the point it started from was put back; the integrator's
    /// stages and the outputs no longer match it.
    #[inline]
    pub(super) fn step_refused(&mut self) {
        self.derivative = false;
        self.outputs = false;
    }

    /// The outputs at the current point were evaluated into the raw outputs.
    #[inline]
    pub(super) fn outputs_evaluated(&mut self) {
        self.outputs = true;
    }

    /// The outputs at the end of a step from a point set from outside are finite.
    #[inline]
    pub(super) fn outputs_found_finite(&mut self) {
        self.outputs_vetted = true;
    }

    /// The outputs were read, which moves the angle reference to them.
    #[inline]
    pub(super) fn outputs_read(&mut self) {
        self.angle_reference = true;
    }

    /// A snapshot was restored: parameters in effect, everything else stale, and
    /// the angle reference the snapshot's (`angle_reference`: it had one).
    pub(super) fn restored(&mut self, angle_reference: bool) {
        *self = Freshness {
            angle_reference,
            ..Freshness::NEW
        };
    }

    /// The time, state or inputs moved.
    #[inline]
    fn point_moved(&mut self) {
        self.derivative = false;
        self.outputs = false;
        self.outputs_vetted = false;
    }

    /// The integrator's first stage holds f(time, state, inputs).
    #[inline]
    pub(super) fn derivative_current(&self) -> bool {
        self.derivative
    }

    /// Parameters were set that are not yet in effect.
    #[inline]
    pub(super) fn parameters_pending(&self) -> bool {
        self.parameters_pending
    }

    /// The state was set from outside since it was last checked and projected.
    #[inline]
    pub(super) fn state_needs_check(&self) -> bool {
        !self.state_admitted
    }

    /// The raw outputs are those at the current point.
    #[inline]
    pub(super) fn outputs_current(&self) -> bool {
        self.outputs
    }

    /// The next step must evaluate the outputs at its end and refuse where one is
    /// not finite.
    #[inline]
    pub(super) fn outputs_need_vetting(&self) -> bool {
        !self.outputs_vetted
    }

    /// Angles unwrap from the reference the last read left.
    #[inline]
    pub(super) fn has_angle_reference(&self) -> bool {
        self.angle_reference
    }
}

#[cfg(test)]
mod tests {
    use super::Freshness;

    /// Everything fresh, as after a vetted step whose outputs were read.
    fn all_fresh() -> Freshness {
        let mut f = Freshness::NEW;
        f.state_admitted(false);
        f.stepped(false);
        f.outputs_evaluated();
        f.outputs_found_finite();
        f.outputs_read();
        f
    }

    #[test]
    fn moving_the_point_keeps_the_state_check_and_the_angle_reference() {
        for event in [Freshness::time_set as fn(&mut Freshness), Freshness::inputs_set] {
            let mut f = all_fresh();
            event(&mut f);
            assert!(!f.derivative_current() && !f.outputs_current() && f.outputs_need_vetting());
            assert!(!f.state_needs_check() && f.has_angle_reference() && !f.parameters_pending());
        }
    }

    #[test]
    fn a_state_set_from_outside_is_checked_again_and_restarts_the_angles_unless_continuous() {
        let mut f = all_fresh();
        f.state_set_continuously();
        assert!(f.state_needs_check() && f.outputs_need_vetting() && f.has_angle_reference());
        f.state_set();
        assert!(f.state_needs_check() && !f.has_angle_reference() && !f.derivative_current());
    }

    #[test]
    fn parameters_stay_pending_until_applied_which_stales_as_a_state_set_does() {
        let mut f = all_fresh();
        f.parameter_set();
        assert!(f.parameters_pending() && f.derivative_current() && f.outputs_current());
        f.parameters_applied();
        assert!(!f.parameters_pending() && f.state_needs_check() && !f.has_angle_reference());
    }

    #[test]
    fn a_projection_invalidates_the_derivative_and_a_refused_step_the_outputs() {
        let mut f = all_fresh();
        f.stepped(true);
        assert!(!f.derivative_current() && !f.outputs_current() && !f.outputs_need_vetting());
        let mut f = all_fresh();
        f.state_admitted(true);
        assert!(!f.derivative_current() && !f.state_needs_check());
        let mut f = all_fresh();
        f.step_refused();
        assert!(!f.derivative_current() && !f.outputs_current() && f.has_angle_reference());
    }

    #[test]
    fn a_restore_keeps_only_the_snapshots_angle_reference() {
        for reference in [false, true] {
            let mut f = all_fresh();
            f.parameter_set();
            f.restored(reference);
            assert_eq!(f.has_angle_reference(), reference);
            assert!(!f.parameters_pending() && f.state_needs_check() && f.outputs_need_vetting());
            assert!(!f.derivative_current() && !f.outputs_current());
        }
    }
}
