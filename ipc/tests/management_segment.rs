//! `session::management` makes iceoryx2's management segment before iceoryx2 would,
//! so its name, size and first word must be iceoryx2's own: pinned here against
//! iceoryx2 itself (a node created the plain iceoryx2 way, without this crate's
//! preparation), so that an upgrade of iceoryx2 that renames or reshapes the segment
//! fails here instead of silently reopening the window where another user can open it.

mod common;

use std::io::Read;

use attitude_ipc::service::iceoryx2_config;
use attitude_ipc::session::Session;
use attitude_ipc::session::management::{MANAGEMENT_LEN, VERSION_WORD, management_path};
use common::{remove_prefix_leftovers, unique_prefix};
use iceoryx2::prelude::*;

#[test]
fn iceoryx2_makes_the_management_segment_this_crate_makes_in_its_place() {
    let prefix = unique_prefix("mgmt");
    let root = std::env::temp_dir().join(format!("attitude-mgmt-pin-{}", std::process::id()));
    std::fs::create_dir_all(&root).unwrap();
    let session = Session {
        root: root.join(""),
        prefix: prefix.clone(),
        moved: None,
    };
    let path = management_path(&prefix);
    assert!(!path.exists(), "{} exists before any node", path.display());
    let node = NodeBuilder::new()
        .config(&iceoryx2_config(&session).unwrap())
        .create::<ipc::Service>()
        .expect("a plain iceoryx2 node");
    let found = std::fs::metadata(&path).map(|m| m.len());
    let mut word = [0u8; 8];
    let read = std::fs::File::open(&path).and_then(|mut f| f.read_exact(&mut word));
    drop(node);
    remove_prefix_leftovers(&prefix);
    let _ = std::fs::remove_dir_all(&root);
    assert_eq!(
        found.ok(),
        Some(MANAGEMENT_LEN),
        "iceoryx2 no longer makes {} of {MANAGEMENT_LEN} bytes",
        path.display()
    );
    read.unwrap();
    assert_eq!(
        u64::from_ne_bytes(word),
        VERSION_WORD,
        "iceoryx2's version word changed"
    );
}
