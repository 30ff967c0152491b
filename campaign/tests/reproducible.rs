//! One campaign seed: run k's numbers come from (seed, k) alone, so the outputs are
//! the same bytes on one thread, on two, and assembled from chunks run apart in any
//! order; and any run, run again alone, is the run the campaign recorded.

mod common;

use attitude_campaign::engine::{prepare_dir, run_chunk};
use attitude_campaign::journal::{Journal, read_journal};
use attitude_campaign::outputs::write_outputs;
use attitude_campaign::rerun::{campaign_in, rerun};
use common::{CLOSED_LOOP, campaign, out_dir, outputs, run};

#[test]
fn outputs_are_the_same_bytes_on_one_thread_two_threads_and_from_chunks() {
    let c = campaign(CLOSED_LOOP);
    let (one, two, chunks) = (out_dir("one_thread"), out_dir("two_threads"), out_dir("chunks"));
    let report = run(&c, &one, 1);
    assert!(report.summary.complete && !report.stopped);
    run(&c, &two, 2);
    // Chunks of uneven size, run apart and journaled last first, as a cluster's
    // workers may finish them.
    let _lock = prepare_dir(&c, &chunks, false).unwrap();
    let (mut journal, _) = Journal::open(&chunks, false).unwrap();
    for range in [17..24, 5..17, 0..5] {
        journal.append_frames(&run_chunk(&c, range).unwrap()).unwrap();
    }
    journal.flush().unwrap();
    write_outputs(&c, &chunks).unwrap();
    let expected = outputs(&one);
    assert!(
        expected.len() > 4,
        "figures were drawn: {:?}",
        expected.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for other in [&two, &chunks] {
        let got = outputs(other);
        assert_eq!(got.len(), expected.len());
        for ((name, a), (_, b)) in expected.iter().zip(&got) {
            assert!(
                a == b,
                "{name} differs between {} and {}",
                one.display(),
                other.display()
            );
        }
    }
    // The journals hold the same records in another order.
    let mut a = read_journal(&one).unwrap();
    let mut b = read_journal(&chunks).unwrap();
    a.sort_by_key(|r| r.run);
    b.sort_by_key(|r| r.run);
    assert_eq!(
        a.iter().map(|r| r.to_bytes()).collect::<Vec<_>>(),
        b.iter().map(|r| r.to_bytes()).collect::<Vec<_>>()
    );
    // Something happened: the dispersions differ from run to run.
    assert_ne!(a[0].values, a[1].values);
}

#[test]
fn any_run_reproduces_alone_with_the_metrics_the_campaign_recorded() {
    let c = campaign(CLOSED_LOOP);
    let dir = out_dir("rerun");
    run(&c, &dir, 2);
    let records = read_journal(&dir).unwrap();
    let again = campaign_in(&dir).unwrap();
    for k in [0, 13, 23] {
        let record = records.iter().find(|r| r.run == k).unwrap();
        let (trajectory, failure) = rerun(&again, k).unwrap();
        assert_eq!(failure, record.failure);
        assert_eq!(trajectory.rows.len() as u64, c.steps() + 1);
        let column = |name: &str| trajectory.column(name).unwrap();
        // final_rate: omega_x at the stop time; peak_torque: max |M_x| over the run.
        let final_rate = *column("omega_x").last().unwrap();
        let peak = column("M_x").iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let least_energy = column("T_rot").iter().fold(f64::INFINITY, |m, v| m.min(*v));
        assert_eq!(record.metrics[1].to_bits(), final_rate.to_bits(), "run {k}");
        assert_eq!(record.metrics[2].to_bits(), peak.to_bits(), "run {k}");
        assert_eq!(record.metrics[4].to_bits(), least_energy.to_bits(), "run {k}");
        // The values recorded are those the plant started from.
        let first = &trajectory.rows[0];
        for name in ["omega_x", "omega_z", "q1", "q2", "q3", "q4"] {
            let i = c.plan.columns.iter().position(|n| n == name).unwrap();
            let j = trajectory.column_index(name).unwrap();
            assert_eq!(record.values[i].to_bits(), first[j].to_bits(), "run {k}: {name}");
        }
    }
}
