//! Compiles the FMI 2.0 logger shim (src/fmi/logger.c): the logger an FMU calls is
//! C-variadic, which stable Rust cannot define.

fn main() {
    println!("cargo:rerun-if-changed=src/fmi/logger.c");
    cc::Build::new()
        .file("src/fmi/logger.c")
        .compile("attitude_campaign_fmi2_logger");
}
