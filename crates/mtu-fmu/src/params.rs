//! The parameter layer of the FMU: a preset (TOML in `resources/presets/`) plus the
//! parameters the master set explicitly.
//!
//! **Override rule.** Every model parameter has a "set by the master" flag. A parameter set
//! with `fmi2SetReal/Integer/Boolean/String` (before `fmi2ExitInitializationMode`) overrides
//! the preset, whatever its value, even if it equals the start value; a parameter never set
//! takes the preset's value. The order of the calls does not matter (the preset may be chosen
//! after the overrides). `fmi2Reset` clears every flag. A master that writes every start
//! value of the model description therefore pins all of them (they are the values of the
//! default preset, `rat_plantaris`); such a master selects a preset by not writing the
//! parameters it wants from the preset.

use std::path::{Path, PathBuf};

use fmi2_slave::{Variability, Variable};
use muscle::metabolics::FibreType;
use muscle::params::{preset_toml, MuscleParams, PRESETS};

/// Where a model parameter lives in [`MuscleParams`], by its FMI base type.
#[derive(Debug)]
pub enum Slot<'a> {
    /// A Real parameter.
    Real(&'a mut f64),
    /// An Integer parameter stored as a count or a 1-based index.
    Index(&'a mut usize),
    /// A Boolean parameter.
    Bool(&'a mut bool),
    /// The String parameter `fibre_type` (`"fast"` / `"slow"`).
    Fibre(&'a mut FibreType),
}

/// The model parameters of [`MuscleParams`] that the FMU exposes (all but `name`), one
/// declaration each: the [`Field`] (its bit in [`Layer::set`] is its position here), the
/// `MuscleParams` field (also the variable name), the value reference, the [`Slot`] kind and
/// the remaining model-description attributes (unit, range, description). The start value
/// is the field's value in the default preset. Everything else (value references,
/// variables, get/set dispatch, the override layer, the serialized parameter block) is
/// generated from this table.
macro_rules! muscle_parameters {
    ($( $variant:ident => $field:ident, $vr:ident = $vrn:literal, $kind:ident, $attrs:expr; )*) => {
        /// The model parameters of [`MuscleParams`] that the FMU exposes (all but `name`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[repr(u8)]
        pub enum Field {
            $(
                #[doc = concat!("`", stringify!($field), "`")]
                $variant,
            )*
        }

        /// Every field, in declaration order (the bit of a field in [`Layer::set`] is its
        /// index).
        pub const FIELDS: &[Field] = &[$(Field::$variant),*];

        /// Value references of the model parameters (part of the model description).
        pub mod field_vr {
            $(
                #[doc = concat!("parameter `", stringify!($field), "`")]
                pub const $vr: u32 = $vrn;
            )*
        }

        impl Field {
            /// The field with value reference `vr`, if it is a model parameter.
            pub fn from_vr(vr: u32) -> Option<Field> {
                match vr {
                    $($vrn => Some(Field::$variant),)*
                    _ => None,
                }
            }
            /// Its value reference.
            pub fn vr(self) -> u32 {
                match self {
                    $(Field::$variant => $vrn,)*
                }
            }
            /// Its variable name (the `MuscleParams` field).
            pub fn name(self) -> &'static str {
                match self {
                    $(Field::$variant => stringify!($field),)*
                }
            }
            /// Its storage in `p`.
            pub fn slot(self, p: &mut MuscleParams) -> Slot<'_> {
                match self {
                    $(Field::$variant => Slot::$kind(&mut p.$field),)*
                }
            }
            /// Copies this field from `src` to `dst`.
            pub fn copy(self, dst: &mut MuscleParams, src: &MuscleParams) {
                match self {
                    $(Field::$variant => dst.$field = src.$field,)*
                }
            }
            fn attributes(self) -> fn(Variable) -> Variable {
                match self {
                    $(Field::$variant => $attrs,)*
                }
            }
        }
    };
}

muscle_parameters! {
    NMasses => n_masses, N_MASSES = 210, Index, |v| v.min(0.0).max(256.0)
        .description("Number of point masses N; 0 = massless root model");
    Scale => scale, SCALE = 211, Real, |v| v.unit("1").min(0.001).max(1000.0)
        .description("Geometric length scale s (> 0)");
    OptimalLength => optimal_length, OPTIMAL_LENGTH = 212, Real, |v| v.unit("m").min(0.0001).max(10.0)
        .description("Optimal length l0 at the root scale (> 0)");
    MaxIsometricStress => max_isometric_stress, MAX_ISOMETRIC_STRESS = 213, Real, |v| v.unit("Pa").min(1000.0).max(10000000.0)
        .description("Maximum isometric stress sigma0 (> 0)");
    Density => density, DENSITY = 214, Real, |v| v.unit("kg/m3").min(100.0).max(100000.0)
        .description("Muscle density rho (> 0)");
    AspectRatio => aspect_ratio, ASPECT_RATIO = 215, Real, |v| v.unit("1").min(0.1).max(10000.0)
        .description("Aspect ratio l0 / diameter (> 0)");
    MaxStrainRate => max_strain_rate, MAX_STRAIN_RATE = 216, Real, |v| v.unit("1/s").min(0.01).max(1000.0)
        .description("Maximum strain rate edot0 (> 0)");
    TauAct => tau_act, TAU_ACT = 217, Real, |v| v.unit("s").min(0.0001).max(10.0)
        .description("Activation time constant tau_act (> 0)");
    Beta => beta, BETA = 218, Real, |v| v.unit("1").min(0.001).max(1.0)
        .description("Deactivation ratio beta in (0, 1]");
    Damping => damping, DAMPING = 219, Real, |v| v.unit("1").min(0.0).max(1000.0)
        .description("Non-dimensional parallel damping d");
    Tendon => tendon, TENDON = 220, Bool, |v| v
        .description("Series tendon (spec section 6; needs n_masses >= 1)");
    TendonSlackLength => tendon_slack_length, TENDON_SLACK_LENGTH = 221, Real, |v| v.unit("m").min(0.0001).max(10.0)
        .description("Tendon slack length at the root scale (> 0; scales with s)");
    TendonStiffnessFactor => tendon_stiffness_factor, TENDON_STIFFNESS_FACTOR = 222, Real, |v| v.unit("1").min(0.001).max(1000.0)
        .description("Tendon stiffness factor k_t (> 0; scales the strain axis)");
    HistoryEffects => history_effects, HISTORY_EFFECTS = 223, Bool, |v| v
        .description("History-dependent force enhancement and depression (spec section 7; massless model only)");
    AddedMass => added_mass, ADDED_MASS = 224, Real, |v| v.unit("kg").min(0.0).max(1000.0)
        .description("Added mass (Chapter 4), absolute");
    AddedMassIndex => added_mass_index, ADDED_MASS_INDEX = 225, Index, |v| v.min(1.0).max(256.0)
        .description("Point mass carrying lumped added mass, 1-based from the fixed end (9 of 16 = 56 %)");
    AddedMassDistributed => added_mass_distributed, ADDED_MASS_DISTRIBUTED = 226, Bool, |v| v
        .description("Spread the added mass evenly over all point masses");
    FibreType => fibre_type, FIBRE_TYPE = 202, Fibre, |v| v
        .description("Fibre type \"fast\" or \"slow\" (selects the metabolic constants)");
}

impl Field {
    /// The fixed parameter declared for this field, with the value in `start` as its start
    /// value.
    pub fn variable(self, start: &MuscleParams) -> Variable {
        let (vr, name) = (self.vr(), self.name());
        let mut p = start.clone();
        let v = match self.slot(&mut p) {
            Slot::Real(x) => Variable::real(vr, name).start(*x),
            Slot::Index(x) => Variable::integer(vr, name).start(*x as i32),
            Slot::Bool(x) => Variable::boolean(vr, name).start(*x),
            Slot::Fibre(x) => Variable::string(vr, name).start(fibre_name(*x)),
        };
        (self.attributes())(v.parameter(Variability::Fixed))
    }
}

/// The preset name plus the master's explicit values.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// `preset` parameter.
    pub preset: String,
    /// Values the master set (only the flagged fields matter).
    pub explicit: MuscleParams,
    /// Bit `i` set: field `FIELDS[i]` was set by the master.
    pub set: u32,
}

impl Layer {
    /// Nothing set, preset `preset`.
    pub fn new(preset: &str) -> Self {
        Layer {
            preset: preset.to_owned(),
            explicit: MuscleParams::default(),
            set: 0,
        }
    }

    /// Marks `f` as set by the master.
    pub fn mark(&mut self, f: Field) {
        self.set |= 1 << (f as u32);
    }

    /// Was `f` set by the master?
    pub fn is_set(&self, f: Field) -> bool {
        self.set & (1 << (f as u32)) != 0
    }

    /// The preset with the explicit values applied.
    pub fn apply(&self, preset: &MuscleParams) -> MuscleParams {
        let mut p = preset.clone();
        for &f in FIELDS {
            if self.is_set(f) {
                f.copy(&mut p, &self.explicit);
            }
        }
        p
    }
}

/// Loads preset `name`: `resources/presets/<name>.toml` when the FMU knows its resource
/// directory and the file exists there, otherwise the identical copy built into the library
/// (so an FMU instantiated without a resource location still works). Errors name the preset
/// and list the available ones.
pub fn load_preset(resource_dir: Option<&Path>, name: &str) -> Result<MuscleParams, String> {
    let plain = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    let listing = || {
        let mut names: Vec<String> = PRESETS.iter().map(|s| s.to_string()).collect();
        if let Some(dir) = resource_dir {
            if let Ok(rd) = std::fs::read_dir(dir.join("presets")) {
                for e in rd.flatten() {
                    let p = e.path();
                    if p.extension().is_some_and(|x| x == "toml") {
                        if let Some(s) = p.file_stem().and_then(|s| s.to_str()) {
                            if !names.iter().any(|n| n == s) {
                                names.push(s.to_owned());
                            }
                        }
                    }
                }
            }
        }
        names.join(", ")
    };
    if !plain {
        return Err(format!(
            "invalid parameter `preset` = \"{name}\": must be the name of a preset in resources/presets/ (one of {})",
            listing()
        ));
    }
    let file = resource_dir.map(|d| d.join("presets").join(format!("{name}.toml")));
    let text = match file.as_ref().filter(|f| f.is_file()) {
        Some(f) => std::fs::read_to_string(f)
            .map_err(|e| format!("cannot read preset file {}: {e}", f.display()))?,
        None => match preset_toml(name) {
            Some(t) => t.to_owned(),
            None => {
                return Err(format!(
                    "invalid parameter `preset` = \"{name}\": no such preset (one of {})",
                    listing()
                ))
            }
        },
    };
    MuscleParams::from_toml(&text).map_err(|e| format!("preset `{name}`: {e}"))
}

/// Where the `curves` parameter points: `""` is the thesis curves built into the library; a
/// relative path is looked up in `resources/curves/`; an absolute path is used as is.
pub fn curves_path(resource_dir: Option<&Path>, name: &str) -> Result<Option<PathBuf>, String> {
    if name.is_empty() {
        return Ok(None);
    }
    let p = Path::new(name);
    if p.is_absolute() {
        return Ok(Some(p.to_owned()));
    }
    if p.components()
        .any(|c| matches!(c, std::path::Component::ParentDir))
    {
        return Err(format!(
            "invalid parameter `curves` = \"{name}\": a relative path must stay inside resources/curves/"
        ));
    }
    match resource_dir {
        Some(d) => Ok(Some(d.join("curves").join(p))),
        None => Err(format!(
            "invalid parameter `curves` = \"{name}\": the FMU has no resource directory (fmuResourceLocation) to look it up in; give an absolute path"
        )),
    }
}

/// `"fast"` / `"slow"`.
pub fn fibre_name(f: FibreType) -> &'static str {
    match f {
        FibreType::Fast => "fast",
        FibreType::Slow => "slow",
    }
}

/// Parses a fibre type name.
pub fn parse_fibre(s: &str) -> Result<FibreType, String> {
    match s {
        "fast" => Ok(FibreType::Fast),
        "slow" => Ok(FibreType::Slow),
        _ => Err(format!(
            "invalid parameter `fibre_type` = \"{s}\": must be \"fast\" or \"slow\""
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explicit_values_override_the_preset_whatever_the_order() {
        let fast = load_preset(None, "fibre_bundle_fast").unwrap();
        let rat = load_preset(None, "rat_plantaris").unwrap();
        let mut l = Layer::new("rat_plantaris");
        l.explicit.damping = 0.08;
        l.mark(Field::Damping);
        // setting a value equal to the preset's still counts as set
        l.explicit.n_masses = 16;
        l.mark(Field::NMasses);
        l.preset = "fibre_bundle_fast".into();
        let p = l.apply(&fast);
        assert_eq!(p.damping, 0.08);
        assert_eq!(p.n_masses, 16);
        assert_eq!(p.optimal_length, fast.optimal_length);
        assert_ne!(p.optimal_length, rat.optimal_length);
    }

    #[test]
    fn unknown_or_unsafe_preset_names_are_rejected_with_the_list() {
        let e = load_preset(None, "nope").unwrap_err();
        assert!(e.contains("`preset`") && e.contains("rat_plantaris"), "{e}");
        let e = load_preset(None, "../etc/passwd").unwrap_err();
        assert!(e.contains("`preset`"), "{e}");
        assert!(curves_path(None, "../x.toml").is_err());
        assert_eq!(curves_path(None, "").unwrap(), None);
    }
}
