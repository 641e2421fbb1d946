//! The optimiser settings of the study examples: a base configuration with the TOML overrides
//! of `STUDY_CFG` (e.g. `STUDY_CFG='iterations = 5'`) and the study's own keys applied.

use trajswarm::mopso::MopsoConfig;

/// `base` with `STUDY_CFG` and then `keys` applied; panics naming what is wrong (an example's
/// settings are the developer's, not a user's input).
pub fn study_config(base: &MopsoConfig, keys: &[(&str, toml::Value)]) -> MopsoConfig {
    let mut t = toml::Table::try_from(base).expect("a configuration is a TOML table");
    let extra: toml::Table = toml::from_str(&std::env::var("STUDY_CFG").unwrap_or_default())
        .expect("STUDY_CFG is a TOML table");
    t.extend(extra);
    for (k, v) in keys {
        t.insert((*k).into(), v.clone());
    }
    let config: MopsoConfig = toml::Value::Table(t)
        .try_into()
        .expect("known settings of the right types");
    config.validate().expect("valid settings");
    config
}
