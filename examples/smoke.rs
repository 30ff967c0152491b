use attitude::models::create_plant;
fn main() {
    let mut p = create_plant("RigidSpacecraft").unwrap().unwrap();
    let mut y = vec![0.0; p.description().states.len() + p.description().outputs.len()];
    p.all_outputs(&mut y);
    println!("t=0 {:?}", &y);
    for _ in 0..4000 { p.step(0.01).unwrap(); }
    p.all_outputs(&mut y);
    println!("t={} {:?} stats {:?}", p.time(), &y, p.stats());
}
