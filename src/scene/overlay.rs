//! `KEY=VALUE` settings laid over a scene's `[mps]` table, as if the scene file had named
//! them: how a study runs one candidate operator over a built-in scene without a file.

use super::description::Mps;

/// One `[mps]` key and its value, from `KEY=VALUE`. The value is read as TOML (`0.03`,
/// `true`, `"none"`), and a bare word that is not TOML as a string (`none`), so that
/// `regularisation=none` and `mixed_relaxation=0.03` both read as a user means them.
#[derive(Clone, Debug, PartialEq)]
pub struct MpsSetting {
    pub key: String,
    pub value: toml::Value,
}

impl std::str::FromStr for MpsSetting {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let Some((key, value)) = text.split_once('=') else {
            return Err(format!("'{text}' is not KEY=VALUE"));
        };
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() || value.is_empty() {
            return Err(format!("'{text}' is not KEY=VALUE"));
        }
        let value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(value.to_string()));
        Ok(MpsSetting {
            key: key.to_string(),
            value,
        })
    }
}

impl std::fmt::Display for MpsSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} = {}", self.key, self.value)
    }
}

/// `mps` with `settings` laid over it in order (a later one wins): an unknown key or a value
/// of the wrong kind is the error the scene file would have given.
pub fn overlay(mps: &Mps, settings: &[MpsSetting]) -> Result<Mps, String> {
    if settings.is_empty() {
        return Ok(mps.clone());
    }
    let mut table = toml::Table::try_from(mps).map_err(|e| e.to_string())?;
    for s in settings {
        table.insert(s.key.clone(), s.value.clone());
    }
    let listed = settings
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(", ");
    table
        .try_into()
        .map_err(|e: toml::de::Error| format!("[mps] {listed}: {}", e.message()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SceneDescription;
    use crate::scheme::Regularisation;

    fn dam_break() -> SceneDescription {
        SceneDescription::load("dam-break-3d").unwrap()
    }

    fn setting(text: &str) -> MpsSetting {
        text.parse().unwrap()
    }

    #[test]
    fn values_read_as_toml_and_bare_words_as_strings() {
        assert_eq!(
            setting("mixed_relaxation=0.03").value,
            toml::Value::Float(0.03)
        );
        assert_eq!(setting(" a = 3 ").value, toml::Value::Integer(3));
        assert_eq!(
            setting("regularisation=none").value,
            toml::Value::String("none".into())
        );
        assert_eq!(
            setting("regularisation=\"none\"").value,
            toml::Value::String("none".into())
        );
        for bad in ["regularisation", "=none", "regularisation="] {
            assert!(bad.parse::<MpsSetting>().is_err(), "{bad}");
        }
    }

    #[test]
    fn an_overlay_sets_what_it_names_and_nothing_else() {
        let d = dam_break();
        let set = [
            setting("regularisation=none"),
            setting("mixed_relaxation=0.03"),
        ];
        let mps = overlay(&d.mps, &set).unwrap();
        assert_eq!(mps.regularisation, Some(Regularisation::None));
        assert_eq!(mps.mixed_relaxation, Some(0.03));
        let mut back = mps.clone();
        (back.regularisation, back.mixed_relaxation) =
            (d.mps.regularisation, d.mps.mixed_relaxation);
        assert_eq!(back, d.mps);
        assert_eq!(overlay(&d.mps, &[]).unwrap(), d.mps);
    }

    #[test]
    fn an_unknown_key_or_a_wrong_value_is_a_clear_error() {
        let d = dam_break();
        let e = overlay(&d.mps, &[setting("regularization=none")]).unwrap_err();
        assert!(e.contains("regularization"), "{e}");
        let e = overlay(&d.mps, &[setting("regularisation=sometimes")]).unwrap_err();
        assert!(e.contains("sometimes"), "{e}");
        let e = overlay(&d.mps, &[setting("mixed_relaxation=fast")]).unwrap_err();
        assert!(e.contains("mixed_relaxation"), "{e}");
    }
}
