//! `mps scene [NAME]`: a built-in scene's TOML (the file it is compiled from, so running it
//! with `--scene FILE` reproduces the built-in exactly), or the list of names.

use super::args::SceneArgs;
use mps::error::Error;
use mps::scene::{builtin, SceneDescription, SCENE_NAMES};

pub fn scene(args: &SceneArgs) -> Result<(), Error> {
    match &args.name {
        Some(name) => {
            let text = builtin(name).ok_or_else(|| {
                Error::Config(format!(
                    "no built-in scene {name}; built-in: {}",
                    SCENE_NAMES.join(", ")
                ))
            })?;
            print!("{text}");
        }
        None => {
            for name in SCENE_NAMES {
                let text = builtin(name).expect("listed scenes are built in");
                let description = SceneDescription::from_toml(text)
                    .map(|d| d.description)
                    .unwrap_or_default();
                println!("{name:<20} {description}");
            }
        }
    }
    Ok(())
}
