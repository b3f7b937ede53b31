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

use muscle::metabolics::FibreType;
use muscle::params::{preset_toml, MuscleParams, PRESETS};

/// The model parameters of [`MuscleParams`] that the FMU exposes (all but `name`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Field {
    /// `n_masses`
    NMasses,
    /// `scale`
    Scale,
    /// `optimal_length`
    OptimalLength,
    /// `max_isometric_stress`
    MaxIsometricStress,
    /// `density`
    Density,
    /// `aspect_ratio`
    AspectRatio,
    /// `max_strain_rate`
    MaxStrainRate,
    /// `tau_act`
    TauAct,
    /// `beta`
    Beta,
    /// `damping`
    Damping,
    /// `tendon`
    Tendon,
    /// `tendon_slack_length`
    TendonSlackLength,
    /// `tendon_stiffness_factor`
    TendonStiffnessFactor,
    /// `history_effects`
    HistoryEffects,
    /// `added_mass`
    AddedMass,
    /// `added_mass_index`
    AddedMassIndex,
    /// `added_mass_distributed`
    AddedMassDistributed,
    /// `fibre_type`
    FibreType,
}

/// Every field, in declaration order (the bit of a field in [`Layer::set`] is its index).
pub const FIELDS: [Field; 18] = [
    Field::NMasses,
    Field::Scale,
    Field::OptimalLength,
    Field::MaxIsometricStress,
    Field::Density,
    Field::AspectRatio,
    Field::MaxStrainRate,
    Field::TauAct,
    Field::Beta,
    Field::Damping,
    Field::Tendon,
    Field::TendonSlackLength,
    Field::TendonStiffnessFactor,
    Field::HistoryEffects,
    Field::AddedMass,
    Field::AddedMassIndex,
    Field::AddedMassDistributed,
    Field::FibreType,
];

/// Copies one field from `src` to `dst`.
pub fn copy_field(dst: &mut MuscleParams, src: &MuscleParams, f: Field) {
    match f {
        Field::NMasses => dst.n_masses = src.n_masses,
        Field::Scale => dst.scale = src.scale,
        Field::OptimalLength => dst.optimal_length = src.optimal_length,
        Field::MaxIsometricStress => dst.max_isometric_stress = src.max_isometric_stress,
        Field::Density => dst.density = src.density,
        Field::AspectRatio => dst.aspect_ratio = src.aspect_ratio,
        Field::MaxStrainRate => dst.max_strain_rate = src.max_strain_rate,
        Field::TauAct => dst.tau_act = src.tau_act,
        Field::Beta => dst.beta = src.beta,
        Field::Damping => dst.damping = src.damping,
        Field::Tendon => dst.tendon = src.tendon,
        Field::TendonSlackLength => dst.tendon_slack_length = src.tendon_slack_length,
        Field::TendonStiffnessFactor => dst.tendon_stiffness_factor = src.tendon_stiffness_factor,
        Field::HistoryEffects => dst.history_effects = src.history_effects,
        Field::AddedMass => dst.added_mass = src.added_mass,
        Field::AddedMassIndex => dst.added_mass_index = src.added_mass_index,
        Field::AddedMassDistributed => dst.added_mass_distributed = src.added_mass_distributed,
        Field::FibreType => dst.fibre_type = src.fibre_type,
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
        for f in FIELDS {
            if self.is_set(f) {
                copy_field(&mut p, &self.explicit, f);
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
