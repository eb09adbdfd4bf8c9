//! Preset scenes embedded in the program (`assets/scenes/*.toml`).

/// An embedded scene.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Name, as given on the command line.
    pub name: &'static str,
    /// The TOML text.
    pub text: &'static str,
}

/// All presets, in the order `crumble presets` lists them.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "pile",
        text: include_str!("../../assets/scenes/pile.toml"),
    },
    Preset {
        name: "collision",
        text: include_str!("../../assets/scenes/collision.toml"),
    },
    Preset {
        name: "servo-box",
        text: include_str!("../../assets/scenes/servo-box.toml"),
    },
    Preset {
        name: "crush-single",
        text: include_str!("../../assets/scenes/crush-single.toml"),
    },
    Preset {
        name: "brazilian",
        text: include_str!("../../assets/scenes/brazilian.toml"),
    },
    Preset {
        name: "paper-a",
        text: include_str!("../../assets/scenes/paper-a.toml"),
    },
    Preset {
        name: "paper-b",
        text: include_str!("../../assets/scenes/paper-b.toml"),
    },
    Preset {
        name: "paper-a-small",
        text: include_str!("../../assets/scenes/paper-a-small.toml"),
    },
    Preset {
        name: "paper-b-small",
        text: include_str!("../../assets/scenes/paper-b-small.toml"),
    },
];

/// The preset called `name`.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}
