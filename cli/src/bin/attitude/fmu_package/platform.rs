//! The platform an FMU's binary is for, and where each standard puts it: FMI 2.0's
//! `linux64`, `darwin64` and `win64` (section 2.3: "64" is 64-bit x86; for any other
//! platform 2.0.5 takes FMI 3.0's platform tuples, so Linux and macOS on ARM64 are
//! `aarch64-linux` and `aarch64-darwin` there too), FMI 3.0's tuples `<arch>-<sys>`
//! (section 2.5.1.4), and the library's name on the platform (`.so`, `.dylib`,
//! `.dll`).
//!
//! The library in an FMU is the one built beside this executable, so the platform
//! is the one this executable was built for ([`Platform::current`]). Only Linux on
//! x86_64 is built and run by the tests; the names of the others are checked
//! against the standards' tables.

/// An operating system the FMU library can be built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Os {
    /// Linux.
    Linux,
    /// macOS.
    Darwin,
    /// Windows.
    Windows,
}

/// A processor architecture the FMU library can be built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arch {
    /// 64-bit x86.
    X86_64,
    /// 64-bit ARM (Apple Silicon, ARM64 Linux and Windows).
    Aarch64,
}

/// An operating system on an architecture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The operating system.
    pub os: Os,
    /// The architecture.
    pub arch: Arch,
}

impl Platform {
    /// The platform this executable, and so the FMU library beside it, was built for.
    pub fn current() -> Result<Platform, String> {
        let os = if cfg!(target_os = "linux") {
            Os::Linux
        } else if cfg!(target_os = "macos") {
            Os::Darwin
        } else if cfg!(target_os = "windows") {
            Os::Windows
        } else {
            return Err(format!(
                "FMUs name no binaries folder for the operating system {}",
                std::env::consts::OS
            ));
        };
        let arch = if cfg!(target_arch = "x86_64") {
            Arch::X86_64
        } else if cfg!(target_arch = "aarch64") {
            Arch::Aarch64
        } else {
            return Err(format!(
                "this packager names no binaries folder for the architecture {}",
                std::env::consts::ARCH
            ));
        };
        Ok(Platform { os, arch })
    }

    /// FMI 3.0's platform tuple: `x86_64-linux`, `aarch64-darwin` ...
    pub fn tuple(self) -> &'static str {
        match (self.arch, self.os) {
            (Arch::X86_64, Os::Linux) => "x86_64-linux",
            (Arch::X86_64, Os::Darwin) => "x86_64-darwin",
            (Arch::X86_64, Os::Windows) => "x86_64-windows",
            (Arch::Aarch64, Os::Linux) => "aarch64-linux",
            (Arch::Aarch64, Os::Darwin) => "aarch64-darwin",
            (Arch::Aarch64, Os::Windows) => "aarch64-windows",
        }
    }

    /// The folder under `binaries/` in an FMU of FMI `version` (3, else 2).
    pub fn folder(self, version: u32) -> &'static str {
        match (version, self.arch, self.os) {
            (3, ..) => self.tuple(),
            (_, Arch::X86_64, Os::Linux) => "linux64",
            (_, Arch::X86_64, Os::Darwin) => "darwin64",
            (_, Arch::X86_64, Os::Windows) => "win64",
            (_, Arch::Aarch64, _) => self.tuple(),
        }
    }

    /// The extension of a shared library on the platform, without the dot.
    pub fn library_extension(self) -> &'static str {
        match self.os {
            Os::Linux => "so",
            Os::Darwin => "dylib",
            Os::Windows => "dll",
        }
    }

    /// Where the binary of `model` goes in an FMU of FMI `version`:
    /// `binaries/<folder>/<model>.<extension>`.
    pub fn binary_path(self, version: u32, model: &str) -> String {
        format!("binaries/{}/{model}.{}", self.folder(version), self.library_extension())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every platform with its FMI 2.0 folder, FMI 3.0 tuple and library extension,
    /// as the standards' tables give them.
    const TABLE: [(Os, Arch, &str, &str, &str); 6] = [
        (Os::Linux, Arch::X86_64, "linux64", "x86_64-linux", "so"),
        (Os::Darwin, Arch::X86_64, "darwin64", "x86_64-darwin", "dylib"),
        (Os::Windows, Arch::X86_64, "win64", "x86_64-windows", "dll"),
        (Os::Linux, Arch::Aarch64, "aarch64-linux", "aarch64-linux", "so"),
        (Os::Darwin, Arch::Aarch64, "aarch64-darwin", "aarch64-darwin", "dylib"),
        (Os::Windows, Arch::Aarch64, "aarch64-windows", "aarch64-windows", "dll"),
    ];

    #[test]
    fn each_platform_is_named_as_each_standard_says() {
        for (os, arch, fmi2, fmi3, extension) in TABLE {
            let p = Platform { os, arch };
            assert_eq!(p.folder(2), fmi2, "{p:?}");
            assert_eq!(p.folder(3), fmi3, "{p:?}");
            assert_eq!(p.library_extension(), extension, "{p:?}");
            assert_eq!(p.binary_path(2, "M"), format!("binaries/{fmi2}/M.{extension}"));
            assert_eq!(p.binary_path(3, "M"), format!("binaries/{fmi3}/M.{extension}"));
        }
    }

    #[test]
    fn this_build_names_its_own_platform() {
        let p = Platform::current().expect("the platforms this crate is built on are named");
        assert_eq!(
            p.tuple(),
            format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS).replace("macos", "darwin")
        );
        assert_eq!(p.library_extension(), std::env::consts::DLL_EXTENSION);
    }
}
