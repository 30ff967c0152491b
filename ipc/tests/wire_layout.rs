//! The wire format has one source, `src/payload.rs`: the C header's wire constants
//! and structs are generated from it here and must equal what `include/attitude_plant.h`
//! holds (`ATTITUDE_WRITE_HEADER=1` rewrites the header's generated parts), and a C
//! program compiled against the header reports every field's offset and size. Any
//! difference of a field, an offset, a size or a constant fails. (Python's Zenoh
//! client, `attitude.remote`, has its own layout, `python/attitude/_wire.py`, which
//! `python/tests/test_remote_wire.py` compares with the header the same way.)

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

use attitude_ipc::payload::{ControlKind, Status, StepKind, WIRE_CONSTANTS, WIRE_STRUCTS, WireStruct};

fn ipc_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `CamelCase` as `CAMEL_CASE`.
fn screaming(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if i > 0 && c.is_uppercase() {
            out.push('_');
        }
        out.extend(c.to_uppercase());
    }
    out
}

/// The C name of a wire constant.
fn c_constant(name: &str) -> String {
    assert!(
        WIRE_CONSTANTS.iter().any(|(n, _)| *n == name),
        "{name} is not in WIRE_CONSTANTS"
    );
    format!("ATTITUDE_{name}")
}

/// A field's C declaration from its Rust type: `double inputs[ATTITUDE_MAX_INPUTS]`.
fn c_field(rust_type: &str, name: &str) -> String {
    let mut ty = rust_type.replace(' ', "");
    let mut dims = Vec::new();
    while let Some(inner) = ty.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
        let (element, count) = inner.rsplit_once(';').expect("an array type");
        dims.push(c_constant(count));
        ty = element.to_string();
    }
    let base = match ty.as_str() {
        "u8" => "uint8_t".to_string(),
        "u32" => "uint32_t".to_string(),
        "u64" => "uint64_t".to_string(),
        "f64" => "double".to_string(),
        other => {
            let s = WIRE_STRUCTS.iter().find(|s| s.name == other);
            s.unwrap_or_else(|| panic!("no C type for {other}")).c_name.to_string()
        }
    };
    let dims: String = dims.iter().map(|d| format!("[{d}]")).collect();
    format!("{base} {name}{dims}")
}

/// The generated constants: statuses, request kinds, limits, variable types.
fn c_constants() -> String {
    let mut out = String::from("/* Server statuses (enum Status). */\n");
    for s in Status::ALL {
        out += &format!(
            "#define ATTITUDE_STATUS_{} {}\n",
            screaming(&format!("{s:?}")),
            *s as u32
        );
    }
    out += "/* Step request kinds (enum StepKind) and control request kinds (enum ControlKind). */\n";
    for k in StepKind::ALL {
        out += &format!(
            "#define ATTITUDE_STEP_KIND_{} {}\n",
            screaming(&format!("{k:?}")),
            *k as u32
        );
    }
    for k in ControlKind::ALL {
        out += &format!(
            "#define ATTITUDE_CONTROL_KIND_{} {}\n",
            screaming(&format!("{k:?}")),
            *k as u32
        );
    }
    out += "/* Wire limits and variable types (every value travels as a double: an Integer\n";
    out += " * holding an integral value, a Boolean 0 or 1). */\n";
    for (name, value) in WIRE_CONSTANTS {
        out += &format!("#define {} {value}\n", c_constant(name));
    }
    out
}

/// The generated structs and their size checks.
fn c_structs() -> String {
    let mut out = String::new();
    for s in WIRE_STRUCTS {
        out += &format!("typedef struct {} {{\n", s.c_name);
        for f in s.fields {
            out += &format!("    {};\n", c_field(f.rust_type, f.name));
        }
        out += &format!("}} {};\n\n", s.c_name);
    }
    for (assert, guard) in [("static_assert", "#ifdef __cplusplus"), ("_Static_assert", "#else")] {
        out += &format!("{guard}\n");
        for s in WIRE_STRUCTS.iter().filter(|s| s.size > 64) {
            out += &format!(
                "{assert}(sizeof({}) == {}, \"layout of payload.rs\");\n",
                s.c_name, s.size
            );
        }
    }
    out + "#endif\n"
}

const GENERATED_BY: &str = "generated from ipc/src/payload.rs by ipc/tests/wire_layout.rs";

/// The header's part between the markers of `what`, and where it stands.
fn section(header: &str, what: &str) -> (usize, usize) {
    let begin = format!("/* BEGIN {what}: {GENERATED_BY} */\n");
    let end = format!("/* END {what} */\n");
    let start = header
        .find(&begin)
        .unwrap_or_else(|| panic!("no {begin:?} in the header"))
        + begin.len();
    let stop = header[start..]
        .find(&end)
        .unwrap_or_else(|| panic!("no {end:?} in the header"))
        + start;
    (start, stop)
}

#[test]
fn the_c_headers_wire_part_is_generated_from_payload_rs() {
    let path = ipc_dir().join("include/attitude_plant.h");
    let mut header = std::fs::read_to_string(&path).unwrap();
    let mut differing = Vec::new();
    for (what, generated) in [("wire constants", c_constants()), ("wire structs", c_structs())] {
        let (start, stop) = section(&header, what);
        if header[start..stop] != generated {
            differing.push(what);
            header.replace_range(start..stop, &generated);
        }
    }
    if std::env::var_os("ATTITUDE_WRITE_HEADER").is_some() {
        std::fs::write(&path, &header).unwrap();
        return;
    }
    assert!(
        differing.is_empty(),
        "the header's {differing:?} differ from payload.rs; ATTITUDE_WRITE_HEADER=1 cargo test -p attitude-ipc \
         --test wire_layout writes them. The header should read:\n{header}"
    );
}

/// target/release (or debug), where cargo put the test binaries.
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

/// Every struct's size and alignment and every field's offset and size, as
/// `key value` lines with keys `Struct.size`, `Struct.align`, `Struct.field.offset`
/// and `Struct.field.size`, in the given struct names.
fn rust_layout(name_of: impl Fn(&WireStruct) -> &'static str) -> BTreeMap<String, usize> {
    let mut out = BTreeMap::new();
    for s in WIRE_STRUCTS {
        let n = name_of(&s);
        out.insert(format!("{n}.size"), s.size);
        out.insert(format!("{n}.align"), s.align);
        for (i, f) in s.fields.iter().enumerate() {
            out.insert(format!("{n}.{}.offset", f.name), f.offset);
            out.insert(format!("{n}.{}.size", f.name), f.size);
            out.insert(format!("{n}.{}.index", f.name), i);
        }
    }
    out
}

/// Fails with every key that differs between what `side` declares and payload.rs.
fn assert_same(side: &str, theirs: &BTreeMap<String, usize>, rust: &BTreeMap<String, usize>) {
    let mut differences = Vec::new();
    for (key, value) in rust {
        match theirs.get(key) {
            Some(v) if v == value => {}
            Some(v) => differences.push(format!("{key}: {side} {v}, payload.rs {value}")),
            None => differences.push(format!("{key}: missing in {side}, payload.rs {value}")),
        }
    }
    for (key, v) in theirs {
        if !rust.contains_key(key) {
            differences.push(format!("{key}: {side} {v}, not in payload.rs"));
        }
    }
    assert!(
        differences.is_empty(),
        "{side} differs from payload.rs:\n{}",
        differences.join("\n")
    );
}

fn parse_layout(text: &str) -> BTreeMap<String, usize> {
    text.lines()
        .map(|l| {
            let (k, v) = l.rsplit_once(' ').unwrap_or_else(|| panic!("bad line {l:?}"));
            (
                k.to_string(),
                v.parse().unwrap_or_else(|_| panic!("bad number in {l:?}")),
            )
        })
        .collect()
}

#[test]
fn the_header_compiled_lays_every_field_out_as_payload_rs() {
    let mut program = String::from("#include <stdalign.h>\n#include <stddef.h>\n#include <stdio.h>\n");
    program += "#include \"attitude_plant.h\"\n#define F(s, f, i) printf(#s \".\" #f \".offset %zu\\n\" #s \".\" \
                #f \".size %zu\\n\" #s \".\" #f \".index %d\\n\", offsetof(s, f), sizeof(((s *)0)->f), i)\n";
    program += "int main(void) {\n";
    for s in WIRE_STRUCTS {
        let c = s.c_name;
        program += &format!("    printf(\"{c}.size %zu\\n{c}.align %zu\\n\", sizeof({c}), alignof({c}));\n");
        for (i, f) in s.fields.iter().enumerate() {
            program += &format!("    F({c}, {}, {i});\n", f.name);
        }
    }
    program += "    return 0;\n}\n";
    let dir = target_dir().join("c-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let (source, exe) = (dir.join("wire_layout.c"), dir.join("wire_layout"));
    std::fs::write(&source, program).unwrap();
    let status = Command::new("gcc")
        .args(["-std=c11", "-Wall", "-Werror", "-I"])
        .arg(ipc_dir().join("include"))
        .arg(&source)
        .arg("-o")
        .arg(&exe)
        .status()
        .expect("gcc runs");
    assert!(status.success(), "the layout program does not compile");
    let out = Command::new(&exe).output().unwrap();
    assert!(out.status.success());
    let c = parse_layout(&String::from_utf8(out.stdout).unwrap());
    assert_same("the C header", &c, &rust_layout(|s| s.c_name));
}

/// The layout each wire struct's documentation states ("Layout (N bytes ...):
/// `field` type @offset, ..."), read from payload.rs, is the compiled one: the
/// ControlRequest's said 38712 bytes where the static assertion said 38504.
#[test]
fn the_documented_layouts_are_the_compiled_ones() {
    let source = std::fs::read_to_string(ipc_dir().join("src/payload.rs")).unwrap();
    for s in WIRE_STRUCTS {
        let decl = format!("pub struct {} as", s.name);
        let at = source
            .find(&decl)
            .unwrap_or_else(|| panic!("{} is not declared", s.name));
        // The doc comment before the declaration, back to the macro's opening.
        let start = source[..at].rfind("wire_struct! {").unwrap();
        let doc: String = source[start..at]
            .lines()
            .filter_map(|l| l.trim().strip_prefix("///"))
            .collect::<Vec<_>>()
            .join(" ");
        let Some(layout) = doc.split("Layout (").nth(1) else {
            continue;
        };
        let bytes: usize = layout.split_whitespace().next().unwrap().parse().unwrap();
        assert_eq!(bytes, s.size, "{}: the documentation says {bytes} bytes", s.name);
        for f in s.fields {
            let said = format!("`{}` ", f.name);
            let Some(rest) = layout.split(&said).nth(1) else {
                continue;
            };
            let offset: usize = rest
                .split('@')
                .nth(1)
                .and_then(|o| o.trim_start().split(|c: char| !c.is_ascii_digit()).next())
                .and_then(|o| o.parse().ok())
                .unwrap_or_else(|| panic!("{}.{}: no offset in {rest:.40}", s.name, f.name));
            assert_eq!(
                offset, f.offset,
                "{}.{}: the documentation says @{offset}",
                s.name, f.name
            );
        }
    }
}
