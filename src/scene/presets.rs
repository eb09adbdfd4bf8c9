//! Preset scenes embedded in the program (`assets/scenes/*.toml`).

/// An embedded scene.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Name, as given on the command line.
    pub name: &'static str,
    /// The TOML text.
    pub text: &'static str,
}

/// The preset `assets/scenes/<name>.toml`, embedded.
macro_rules! preset {
    ($name:literal) => {
        Preset {
            name: $name,
            text: include_str!(concat!("../../assets/scenes/", $name, ".toml")),
        }
    };
}

/// All presets, in the order `crumble presets` lists them.
pub const PRESETS: &[Preset] = &[
    preset!("pile"),
    preset!("collision"),
    preset!("servo-box"),
    preset!("crush-single"),
    preset!("brazilian"),
    preset!("paper-a"),
    preset!("paper-b"),
    preset!("paper-b-bond-only"),
    preset!("paper-a-small"),
    preset!("paper-b-small"),
];

/// The preset called `name`.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}
