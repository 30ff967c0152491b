//! `Client::attach`: a handle of an existing plant, made from its handle and model by
//! Describe and GetOutputs, carries the layout and outputs its creator's handle has
//! and steps the same plant; the server still answers another client's attach as
//! one of no plant.

mod common;

use std::time::Duration;

use attitude_ipc::payload::Status;
use attitude_ipc::{ClientOptions, PlantClient, PlantSpec, RequestError};
use common::{ProcessGuard, unique_service};

fn connect(service: &str) -> PlantClient {
    let options = ClientOptions {
        connect_timeout: Duration::from_secs(20),
        ..ClientOptions::default()
    };
    PlantClient::connect_with(service, options).expect("the server is up")
}

#[test]
fn an_attached_handle_has_the_creators_layout_and_steps_the_same_plant() {
    let service = unique_service("attach");
    let _server = ProcessGuard::server(&service);
    let mut client = connect(&service);
    let spec = PlantSpec::model("RigidSpacecraft")
        .with("omega_x", 0.3)
        .with("J_xx", 5000.0);
    let mut created = client.create_plant(&spec).unwrap();
    let torque = vec![1.0; created.layout().n_inputs()];
    client.step(&mut created, &torque, 0.1).unwrap();

    let mut attached = client.attach(created.handle(), "RigidSpacecraft").unwrap();
    assert_eq!(attached.layout(), created.layout());
    assert_eq!(attached.time_s().to_bits(), created.time_s().to_bits());
    assert_eq!(attached.outputs(), created.outputs());
    assert_eq!(attached.work_budget_steps(), created.work_budget_steps());
    // The model's start values: the creator's overrides are its own to know.
    let j_xx = attached.layout().parameter_index("J_xx").unwrap();
    assert_ne!(attached.start_values()[j_xx], 5000.0);

    client.step(&mut attached, &torque, 0.1).unwrap();
    client.get_outputs(&mut created).unwrap();
    assert_eq!(attached.outputs(), created.outputs());
    assert_eq!(created.time_s(), attached.time_s());

    // Another client is answered as if there were no such plant.
    let mut other = connect(&service);
    match other.attach(created.handle(), "RigidSpacecraft") {
        Err(RequestError::Rejected(r)) => assert_eq!(r.status(), Some(Status::UnknownPlant), "{r}"),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("another client's attach was answered"),
    }
    client.destroy(created).unwrap();
}

#[test]
fn a_plant_attached_as_another_model_is_refused_with_a_sentence() {
    let service = unique_service("attach-model");
    let _server = ProcessGuard::server(&service);
    let mut client = connect(&service);
    // Another count of outputs, and the same (27 each): the server names the model.
    for (model, named) in [
        ("RigidSpacecraft", "ReactionWheelSpacecraft"),
        ("VscmgSpacecraft", "DualSpinSpacecraft"),
    ] {
        let created = client.create_plant(&PlantSpec::model(model)).unwrap();
        match client.attach(created.handle(), named) {
            Err(RequestError::Rejected(r)) => {
                assert_eq!(r.status(), Some(Status::InvalidArgument), "{r}");
                let sentence = r.to_string();
                assert!(sentence.contains(&format!("is a {model}, not a")), "{sentence}");
                assert!(sentence.contains(named), "{sentence}");
            }
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("a {model} attached as a {named}"),
        }
        client.destroy(created).unwrap();
    }
}
