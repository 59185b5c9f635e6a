//! What an environment is built from: a run file's `[env]` and `[reward]` tables (a file on disk or
//! one bundled in the package), the Python arguments that override their fields, and the track,
//! car and stepping files they name.

use griplimit::config::{ConfigError, Validate, from_table, parse_toml};
use griplimit::env::{EnvConfig, RewardConfig, Shared};
use griplimit::sim::SimConfig;
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The prefix of a file bundled in the package rather than read from disk.
pub const BUNDLED: &str = "bundled:";

/// The repository's tracks, car, stepping and run files, compiled in so that the package works
/// from any directory.
const FILES: &[(&str, &str)] = &[
    ("tracks/brondehach.toml", include_str!("../../tracks/brondehach.toml")),
    ("tracks/oval.toml", include_str!("../../tracks/oval.toml")),
    ("tracks/skidpad.toml", include_str!("../../tracks/skidpad.toml")),
    ("tracks/dragstrip.toml", include_str!("../../tracks/dragstrip.toml")),
    ("configs/cars/155-dtm.toml", include_str!("../../configs/cars/155-dtm.toml")),
    ("configs/sim.toml", include_str!("../../configs/sim.toml")),
    (
        "configs/train/brondehach_pixels.toml",
        include_str!("../../configs/train/brondehach_pixels.toml"),
    ),
    (
        "configs/train/brondehach_state.toml",
        include_str!("../../configs/train/brondehach_state.toml"),
    ),
    ("configs/train/oval_pixels.toml", include_str!("../../configs/train/oval_pixels.toml")),
    ("configs/train/oval_state.toml", include_str!("../../configs/train/oval_state.toml")),
    ("configs/train/paper.toml", include_str!("../../configs/train/paper.toml")),
];

/// The names of the bundled files (`bundled:` + name opens one).
pub fn bundled_names() -> Vec<&'static str> {
    FILES.iter().map(|(n, _)| *n).collect()
}

/// The text of `source`: a bundled file (`bundled:NAME`) or a file on disk.
pub fn read(source: &str) -> Result<String, ConfigError> {
    match source.strip_prefix(BUNDLED) {
        Some(name) => {
            FILES.iter().find(|(n, _)| *n == name).map(|(_, t)| t.to_string()).ok_or_else(|| {
                ConfigError::new(
                    source,
                    "",
                    format!("no such bundled file; bundled are: {}", bundled_names().join(", ")),
                )
            })
        }
        None => std::fs::read_to_string(source)
            .map_err(|e| ConfigError::new(source, "", format!("cannot read file: {e}"))),
    }
}

/// Python values for one table of a file, by field name.
pub type Overrides = Vec<(String, toml::Value)>;

/// What an environment is made of, before it is built.
pub struct EnvSpec {
    /// The run file (`bundled:NAME` or a path); only its `[env]` and `[reward]` tables are read,
    /// its `[ppo]` table is the Rust learner's.
    pub run: String,
    /// Fields of `[env]` and `[reward]` set from Python (unknown names are errors).
    pub env: Overrides,
    pub reward: Overrides,
    /// Dotted keys of the car file set from Python (`tire.pacejka.pdy1`), each one already in it.
    pub car: Overrides,
}

impl EnvSpec {
    /// Parses and validates everything, loads the files and builds what the instances share.
    pub fn build(&self) -> Result<Arc<Shared>, ConfigError> {
        let text = read(&self.run)?;
        let run = Path::new(&self.run);
        let mut doc: toml::Table = parse_toml(&text, run)?;
        if let Some(k) = doc.keys().find(|k| !["env", "reward", "ppo"].contains(&k.as_str())) {
            return Err(ConfigError::new(run, k, "unknown table; expected env, reward and ppo"));
        }
        let bundled = self.run.starts_with(BUNDLED);
        let mut table = |name: &str, overrides: &Overrides| -> Result<toml::Table, ConfigError> {
            let mut t = match doc.remove(name) {
                Some(toml::Value::Table(t)) => t,
                _ => return Err(ConfigError::new(run, name, "missing table")),
            };
            if bundled {
                // the bundled run files name the bundled track, car and stepping files
                for key in ["track", "car", "sim"] {
                    if let Some(toml::Value::String(p)) = t.get_mut(key) {
                        *p = format!("{BUNDLED}{p}");
                    }
                }
            }
            for (k, v) in overrides {
                t.insert(k.clone(), v.clone());
            }
            Ok(t)
        };
        let env_table = table("env", &self.env)?;
        let reward_table = table("reward", &self.reward)?;
        let source = |o: &Overrides, t: &str| -> PathBuf {
            if o.is_empty() {
                run.to_path_buf()
            } else {
                PathBuf::from(format!("{} [{t}] with the Python arguments", self.run))
            }
        };
        let env_file = source(&self.env, "env");
        let env: EnvConfig = from_table(env_table, &env_file)?;
        env.validate(&env_file)?;
        let reward_file = source(&self.reward, "reward");
        let reward: RewardConfig = from_table(reward_table, &reward_file)?;
        reward.validate(&reward_file)?;
        let path = |p: &Path| p.to_string_lossy().into_owned();
        let track = Arc::new(load_track(&path(&env.track))?);
        let car = load_car(&path(&env.car), &self.car)?;
        let sim = load_sim(&path(&env.sim))?;
        Ok(Shared::new(track, car, sim, env, reward))
    }
}

/// A track file (bundled or on disk), parsed and validated.
pub fn load_track(source: &str) -> Result<Track, ConfigError> {
    Track::from_toml_str(&read(source)?, Path::new(source))
}

/// A car file with dotted keys overridden, parsed and validated.
pub fn load_car(source: &str, overrides: &Overrides) -> Result<CarSpec, ConfigError> {
    let text = read(source)?;
    if overrides.is_empty() {
        CarSpec::from_toml_str(&text, Path::new(source))
    } else {
        CarSpec::from_toml_str_with(&text, Path::new(source), overrides)
    }
}

/// A stepping file (bundled or on disk), parsed and validated.
pub fn load_sim(source: &str) -> Result<SimConfig, ConfigError> {
    SimConfig::from_toml_str(&read(source)?, Path::new(source))
}
