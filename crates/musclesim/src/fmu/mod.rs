//! Importing FMI 2.0 and FMI 3.0 Co-Simulation FMUs: unpack, parse the model description,
//! load the binary, and drive instances through the standard call sequence. The version is
//! read from the model description; [`Instance`] hides it from the coupling code.

pub mod archive;
pub mod description;
pub mod instance;

use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use description::{
    Causality, FmiVersion, Initial, ModelDescription, VarType, Variability, Variable,
};
pub use instance::{Instance, LogRecord, SavedState, Status, Value};

use crate::error::{Error, Result};

/// A loaded FMU: its unpacked directory, model description and binary. Cheap to share
/// (`Arc`) between threads; every simulation makes its own [`Instance`]s.
pub struct Fmu {
    /// The `.fmu` file it came from.
    pub path: PathBuf,
    /// Short name for messages (file name, e.g. `mtu.fmu`).
    pub name: String,
    /// Where it was unpacked.
    pub dir: PathBuf,
    /// The model description.
    pub md: ModelDescription,
    pub(crate) api: Api,
}

/// The function table of the binary, by FMI version.
pub(crate) enum Api {
    /// FMI 2.0.
    V2(fmi2_import::Api),
    /// FMI 3.0.
    V3(fmi3_import::Api),
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.path)
            .field("model", &self.md.model_name)
            .finish()
    }
}

impl Fmu {
    /// Unpack (cached), parse and load `path`.
    pub fn load(path: &Path) -> Result<Arc<Fmu>> {
        let name = path
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or("fmu")
            .to_owned();
        if !path.is_file() {
            return Err(Error::MissingFmu(path.to_owned()));
        }
        let dir = archive::unpack(path)?;
        let xml_path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path).map_err(|e| Error::io(&xml_path, e))?;
        let md = ModelDescription::parse(&xml, &name)?;
        let platform = match md.fmi_version {
            FmiVersion::V2 => platform_dir(),
            FmiVersion::V3 => platform_tuple(),
        };
        let lib = dir.join("binaries").join(platform).join(format!(
            "{}{}",
            md.model_identifier,
            std::env::consts::DLL_SUFFIX
        ));
        if !lib.is_file() {
            return Err(Error::Load {
                fmu: name,
                lib,
                msg: format!("the archive has no binary for this platform ({platform})"),
            });
        }
        let load_err = |msg: String| Error::Load {
            fmu: name.clone(),
            lib: lib.clone(),
            msg,
        };
        let (api, version, expected) = match md.fmi_version {
            FmiVersion::V2 => {
                let a = fmi2_import::Api::load(&lib).map_err(load_err)?;
                let v = a.version();
                (Api::V2(a), v, "2.")
            }
            FmiVersion::V3 => {
                let a = fmi3_import::Api::load(&lib).map_err(load_err)?;
                let v = a.version();
                (Api::V3(a), v, "3.")
            }
        };
        if !version.starts_with(expected) {
            let call = match md.fmi_version {
                FmiVersion::V2 => "fmi2GetVersion",
                FmiVersion::V3 => "fmi3GetVersion",
            };
            return Err(Error::Load {
                fmu: name,
                lib,
                msg: format!("{call} returned '{version}', expected {}", md.fmi_version),
            });
        }
        Ok(Arc::new(Fmu {
            path: path.to_owned(),
            name,
            dir,
            md,
            api,
        }))
    }

    /// The unpacked `resources/` directory as a path with a trailing separator (the FMI 3.0
    /// `resourcePath`).
    pub fn resource_path(&self) -> String {
        let mut s = self.dir.join("resources").to_string_lossy().into_owned();
        s.push(std::path::MAIN_SEPARATOR);
        s
    }

    /// `file://` URI of the unpacked `resources/` directory.
    pub fn resource_uri(&self) -> String {
        let p = self.dir.join("resources");
        let mut s = String::from("file://");
        for b in p.to_string_lossy().bytes() {
            match b {
                b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                    s.push(b as char)
                }
                _ => s.push_str(&format!("%{b:02X}")),
            }
        }
        s.push('/');
        s
    }

    /// A human-readable summary (the `info` command).
    pub fn summary(&self) -> String {
        let md = &self.md;
        let mut s = String::new();
        s.push_str(&format!("{} ({})\n", self.name, self.path.display()));
        s.push_str(&format!("  fmi:        {}\n", md.fmi_version));
        s.push_str(&format!("  model:      {}\n", md.model_name));
        if let Some(d) = &md.description {
            s.push_str(&format!("  about:      {d}\n"));
        }
        s.push_str(&format!("  guid:       {}\n", md.guid));
        if let Some(t) = &md.generation_tool {
            s.push_str(&format!("  tool:       {t}\n"));
        }
        s.push_str(&format!(
            "  co-simulation: identifier {}, variable step {}, interpolates inputs {}, output derivatives up to {}, get/set state {}\n",
            md.model_identifier,
            md.can_handle_variable_step,
            md.can_interpolate_inputs,
            md.max_output_derivative_order,
            md.can_get_and_set_state
        ));
        let (st, sp, h, tol) = md.default_experiment;
        let f = |v: Option<f64>| v.map_or("-".to_owned(), |v| v.to_string());
        s.push_str(&format!(
            "  default experiment: start {}, stop {}, step {}, tolerance {}\n",
            f(st),
            f(sp),
            f(h),
            f(tol)
        ));
        s.push_str(&format!("  variables ({}):\n", md.variables.len()));
        s.push_str(&format!(
            "    {:<28} {:>5} {:<8} {:<20} {:<11} {:<12}\n",
            "name", "vr", "type", "causality", "variability", "start"
        ));
        for v in &md.variables {
            s.push_str(&format!(
                "    {:<28} {:>5} {:<8} {:<20} {:<11} {:<12}\n",
                v.name,
                v.vr,
                v.ty.to_string(),
                v.causality.to_string(),
                v.variability.to_string(),
                v.start.as_deref().unwrap_or("")
            ));
        }
        s
    }
}

/// The FMI 3.0 `binaries/<platform tuple>` directory for the running platform
/// (`x86_64-linux`, `aarch64-darwin`, `x86_64-windows`, ...).
pub fn platform_tuple() -> &'static str {
    match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => "x86_64-linux",
        ("x86", "linux") => "x86-linux",
        ("aarch64", "linux") => "aarch64-linux",
        ("x86_64", "macos") => "x86_64-darwin",
        ("aarch64", "macos") => "aarch64-darwin",
        ("x86_64", "windows") => "x86_64-windows",
        ("x86", "windows") => "x86-windows",
        _ => "x86_64-linux",
    }
}

/// The FMU a script asks for as `path`, in FMI version `fmi` (2 or 3): FMI 3.0 picks the
/// sibling `fmi3/<name>.fmu` of `<dir>/<name>.fmu` (the layout `cargo xtask dist` writes),
/// FMI 2.0 the path itself. A path already inside an `fmi3/` directory is kept.
pub fn versioned_path(path: &Path, fmi: u32) -> Result<PathBuf> {
    match fmi {
        2 => Ok(path.to_owned()),
        3 => {
            let parent = path.parent().unwrap_or(Path::new(""));
            if parent.file_name().is_some_and(|d| d == "fmi3") {
                return Ok(path.to_owned());
            }
            let file = path
                .file_name()
                .ok_or_else(|| Error::Config(format!("'{}' names no FMU file", path.display())))?;
            Ok(parent.join("fmi3").join(file))
        }
        other => Err(Error::Config(format!(
            "fmi = {other}: the FMI version must be 2 or 3"
        ))),
    }
}

/// `binaries/<platform>` (FMI 2.0) for the running platform.
pub fn platform_dir() -> &'static str {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "linux64",
        ("linux", "x86") => "linux32",
        ("macos", _) => "darwin64",
        ("windows", "x86_64") => "win64",
        ("windows", _) => "win32",
        _ => "linux64",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versioned_path_picks_the_fmi3_sibling() {
        let p = Path::new("dist/mtu.fmu");
        assert_eq!(
            versioned_path(p, 2).ok(),
            Some(PathBuf::from("dist/mtu.fmu"))
        );
        assert_eq!(
            versioned_path(p, 3).ok(),
            Some(PathBuf::from("dist/fmi3/mtu.fmu"))
        );
        let q = Path::new("dist/fmi3/mtu.fmu");
        assert_eq!(versioned_path(q, 3).ok(), Some(q.to_owned()));
        let e = versioned_path(p, 1).err().map(|e| e.to_string());
        assert!(e.is_some_and(|e| e.contains("must be 2 or 3")));
    }
}
