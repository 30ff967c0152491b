//! `attitude docs`: the models' reference pages, generated from their declarations.

use std::path::PathBuf;

use attitude::models::CATALOG;
use attitude_cli::docs::{index_page, page_file_name, reference_page};

#[derive(clap::Args)]
pub struct DocsArgs {
    /// Directory to write `<Model>.md` and `README.md` into (created if missing).
    #[arg(long, value_name = "DIR", default_value = "docs/models")]
    out: PathBuf,
}

pub fn run(args: DocsArgs) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let write = |name: String, text: String| {
        let path = args.out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    for e in CATALOG {
        write(page_file_name(e.description), reference_page(e.description))?;
    }
    let models: Vec<_> = CATALOG.iter().map(|e| e.description).collect();
    write("README.md".to_string(), index_page(&models))?;
    eprintln!(
        "wrote {} reference pages and an index to {}",
        CATALOG.len(),
        args.out.display()
    );
    Ok(())
}
