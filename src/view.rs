//! What a model shows in a 3D view: which of its variables make its attitude, which
//! make vectors to draw (angular velocity, angular momentum, spin axes, torques), and
//! the frame the attitude is relative to.
//!
//! A model declares this once, in the `view { ... }` block of
//! [`crate::declare_model!`]; the viewers (the Python package's `attitude.view`) read
//! it from [`crate::model::ModelDescription::view`], so a new model gets a view with
//! no viewer code. Every name is one of the model's variables (a parameter, input,
//! state or output), checked when the model is compiled.

/// Where a model's attitude comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewAttitude {
    /// The model has no attitude to show (a controller, a test model).
    None,
    /// The quaternion (q1, q2, q3, q4), q4 scalar, rotating the reference frame into
    /// the body (the reference-to-body direction cosines of eq. 13.71).
    Quaternion([&'static str; 4]),
    /// The 3-2-1 Euler angles (roll phi, pitch theta, yaw psi) of the body relative to
    /// the reference frame \[rad\], for a model without a quaternion.
    Euler321([&'static str; 3]),
    /// Only a pitch angle above the reference frame's x-y plane \[rad\] (a
    /// longitudinal model: no roll, no yaw).
    Pitch(&'static str),
}

/// Which way the reference frame's z axis points when the view is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceZ {
    /// z up (a spacecraft's inertial or orbit frame as drawn).
    Up,
    /// z down (the aircraft convention: north, east, down; body x forward, z down).
    Down,
}

impl ReferenceZ {
    /// "up" or "down", as the viewers name it.
    pub const fn name(self) -> &'static str {
        match self {
            ReferenceZ::Up => "up",
            ReferenceZ::Down => "down",
        }
    }
}

/// The frame a vector's components are written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VectorFrame {
    /// Body axes: the vector turns with the body.
    Body,
    /// Reference-frame axes: the vector is drawn fixed in the reference frame.
    Reference,
}

impl VectorFrame {
    /// "body" or "reference", as the viewers name it.
    pub const fn name(self) -> &'static str {
        match self {
            VectorFrame::Body => "body",
            VectorFrame::Reference => "reference",
        }
    }
}

/// One vector a view draws from the body's centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewVector {
    /// Its name in the view (`omega`, `H`, `wheel_1`).
    pub name: &'static str,
    /// The frame its components are written in.
    pub frame: VectorFrame,
    /// The variables of its x, y and z components.
    pub components: [&'static str; 3],
}

/// What a model shows in a 3D view (see the [module documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelView {
    /// The frame the attitude is relative to, in words (`inertial frame`, `orbit frame`).
    pub reference_frame: &'static str,
    /// Which way the reference frame's z axis is drawn.
    pub reference_z: ReferenceZ,
    /// Where the attitude comes from.
    pub attitude: ViewAttitude,
    /// The vectors to draw.
    pub vectors: &'static [ViewVector],
}

impl ModelView {
    /// The view of a model that declares none: no attitude, no vectors.
    pub const NONE: ModelView = ModelView {
        reference_frame: "",
        reference_z: ReferenceZ::Up,
        attitude: ViewAttitude::None,
        vectors: &[],
    };

    /// Every variable name the view refers to (the attitude's, then each vector's).
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        let attitude: &[&'static str] = match &self.attitude {
            ViewAttitude::None => &[],
            ViewAttitude::Quaternion(q) => q,
            ViewAttitude::Euler321(angles) => angles,
            ViewAttitude::Pitch(pitch) => std::slice::from_ref(pitch),
        };
        attitude
            .iter()
            .copied()
            .chain(self.vectors.iter().flat_map(|v| v.components))
    }
}

#[cfg(test)]
mod tests {
    use crate::models::CATALOG;
    use crate::view::ViewAttitude;

    /// Every catalog model says what its view shows: a reference frame and an
    /// attitude, with a quaternion (when it has one) among its states.
    #[test]
    fn every_catalog_model_declares_a_view_with_an_attitude() {
        for entry in CATALOG {
            let d = entry.description;
            let view = &d.view;
            assert!(!view.reference_frame.is_empty(), "{}: no reference frame", d.name);
            assert_ne!(view.attitude, ViewAttitude::None, "{}: no attitude", d.name);
            if let ViewAttitude::Quaternion(q) = view.attitude {
                for name in q {
                    assert!(
                        d.states.iter().any(|s| s.name == name),
                        "{}: {name} is not a state",
                        d.name
                    );
                }
            }
            for name in view.names() {
                assert!(d.find(name).is_some(), "{}: the view names {name}", d.name);
            }
            for (i, v) in view.vectors.iter().enumerate() {
                let twice = view.vectors[..i].iter().any(|w| w.name == v.name);
                assert!(!twice, "{}: the vector {} is declared twice", d.name, v.name);
            }
        }
    }
}
