//! A sweep's plan: the grid a sweep file asks for (scenes × every combination of the swept
//! values), each run with its `--set` overrides and its output folder, checked before anything
//! runs, and kept as `sweep-plan.json` in the sweep's folder for `--collect`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::cli::run::load_with_overrides;
use crate::export::read_text_file;
use crate::scene::source::{line_column, readable};

/// The plan's file in a sweep's folder.
pub const PLAN_FILE: &str = "sweep-plan.json";

/// A sweep file (TOML), e.g.
///
/// ```toml
/// scenes = ["paper-a-small", "paper-b-small"]
/// set = ["output.every=200"]          # the same for every run (optional)
/// jobs = 2                            # runs at a time on this machine (default: the cores)
/// about = "What the sweep is for."     # the first paragraph of its report (optional)
/// [values]
/// "biaxial.confining_stress" = [0.5e6, 1.0e6, 2.0e6, 4.0e6]
/// ```
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The scenes (preset names, or files relative to the sweep file).
    pub scenes: Vec<String>,
    /// Overrides every run gets, `KEY=VALUE` as for `--set`.
    #[serde(default)]
    pub set: Vec<String>,
    /// Runs at a time (processes of one thread each); default: the machine's cores.
    pub jobs: Option<usize>,
    /// Steps per run (default: each scene's own end).
    pub steps: Option<u64>,
    /// What the sweep is for, a paragraph for the top of its report.
    #[serde(default)]
    pub about: String,
    /// The swept keys (scene fields, as for `--set`) and their values; the grid is every
    /// combination, in the order of the keys (sorted).
    pub values: toml::Table,
}

/// One run of the grid.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlannedRun {
    /// Scene name or path as the sweep file gives it.
    pub scene: String,
    /// The scene as `crumble run` is given it (a path resolved against the sweep file).
    pub scene_source: String,
    /// The swept (key, value) pairs of this run, as TOML text.
    pub swept: Vec<(String, String)>,
    /// Every override of this run: the sweep's fixed ones, then the swept ones.
    pub overrides: Vec<String>,
    /// The run's folder, relative to the sweep's folder.
    pub dir: String,
}

/// The whole plan.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    /// The command line that made the plan.
    pub command: String,
    /// What the sweep is for (the sweep file's `about`).
    pub about: String,
    /// The swept keys, in grid order.
    pub keys: Vec<String>,
    /// Steps per run, if the sweep file caps them.
    pub steps: Option<u64>,
    /// Runs at a time.
    pub jobs: usize,
    /// The runs.
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// Reads a sweep file and lays out its grid, checking every run's scene with its overrides
    /// (so that a bad key or value is reported, with its field and line, before anything runs).
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let text = read_text_file(path, "the sweep file")?;
        let file: SweepFile = toml::from_str(&text).map_err(|e| {
            let place = e.span().map_or(String::new(), |span| {
                let (line, column) = line_column(&text, span.start);
                format!(":{line}:{column}")
            });
            format!(
                "{}{place}: {}",
                path.display(),
                readable(e.message().trim())
            )
        })?;
        let base = path.parent().unwrap_or(Path::new(""));
        Self::from_sweep(&file, base).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The grid of `file`, its scene files resolved against `base`.
    pub fn from_sweep(file: &SweepFile, base: &Path) -> Result<Self, String> {
        if file.scenes.is_empty() {
            return Err("`scenes` is empty: name one or more scenes".to_owned());
        }
        if file.jobs == Some(0) {
            return Err("`jobs` must be at least 1".to_owned());
        }
        let mut axes: Vec<(String, Vec<String>)> = Vec::new();
        for (key, value) in &file.values {
            let toml::Value::Array(values) = value else {
                return Err(format!(
                    "values.\"{key}\": give a list of values, e.g. [1, 2]"
                ));
            };
            if values.is_empty() {
                return Err(format!("values.\"{key}\": the list is empty"));
            }
            let texts = values
                .iter()
                .map(|v| match v {
                    toml::Value::Array(_) | toml::Value::Table(_) => Err(format!(
                        "values.\"{key}\": each value must be a number, string or boolean"
                    )),
                    other => Ok(other.to_string()),
                })
                .collect::<Result<Vec<_>, _>>()?;
            each_value_once(key, values)?;
            axes.push((key.clone(), texts));
        }
        let mut runs = Vec::new();
        for scene in &file.scenes {
            let resolved = base.join(scene);
            let scene_source = if resolved.is_file() {
                resolved.display().to_string()
            } else {
                scene.clone()
            };
            for swept in combinations(&axes) {
                let mut overrides = file.set.clone();
                overrides.extend(swept.iter().map(|(k, v)| format!("{k}={v}")));
                load_with_overrides(&scene_source, &overrides)
                    .map_err(|e| format!("scene {scene:?} with {}: {e}", overrides.join(", ")))?;
                let name = swept
                    .iter()
                    .map(|(k, v)| format!("{k}={}", v.trim_matches('"')))
                    .collect::<Vec<_>>()
                    .join("+");
                let scene_dir = Path::new(scene)
                    .file_stem()
                    .map_or_else(|| scene.clone(), |s| s.to_string_lossy().into_owned());
                let dir = PathBuf::from("runs")
                    .join(scene_dir)
                    .join(if name.is_empty() {
                        "base".to_owned()
                    } else {
                        name
                    });
                runs.push(PlannedRun {
                    scene: scene.clone(),
                    scene_source: scene_source.clone(),
                    swept,
                    overrides,
                    dir: dir.display().to_string(),
                });
            }
        }
        each_in_a_folder_of_its_own(&runs)?;
        Ok(Self {
            command: std::env::args().skip(1).collect::<Vec<_>>().join(" "),
            about: file.about.clone(),
            keys: axes.into_iter().map(|(k, _)| k).collect(),
            steps: file.steps,
            jobs: file.jobs.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
            }),
            runs,
        })
    }

    /// Writes the plan into the sweep's folder `out`.
    pub fn save(&self, out: &Path) -> Result<(), String> {
        crate::export::create_folder(out)?;
        let path = out.join(PLAN_FILE);
        let text = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        crate::export::write_file(&path, text + "\n")
    }

    /// Reads the plan a sweep left in its folder `out`.
    pub fn load(out: &Path) -> Result<Self, String> {
        let path = out.join(PLAN_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "{}: cannot read the sweep's plan ({e}); is this a sweep folder?",
                path.display()
            )
        })?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// Whether every run of `runs` has a folder of its own. Two runs in one folder would be one
/// run collected twice, or, resumed, the second skipped as finished: a scene listed twice, or
/// two scene files of the same name in different folders (a value listed twice is refused
/// before, by [`each_value_once`]).
fn each_in_a_folder_of_its_own(runs: &[PlannedRun]) -> Result<(), String> {
    let mut first_in = std::collections::HashMap::new();
    for run in runs {
        if let Some(first) = first_in.insert(&run.dir, run) {
            let told = |run: &PlannedRun| match run.overrides.as_slice() {
                [] => format!("scene {:?}", run.scene),
                overrides => format!("scene {:?} with {}", run.scene, overrides.join(", ")),
            };
            return Err(format!(
                "{} and {} would both run in {}: list each scene and each value once, and give \
                 scene files of different names",
                told(first),
                told(run),
                run.dir
            ));
        }
    }
    Ok(())
}

/// Whether each of `values` (the list of the key `key`) is listed once, a number once
/// whichever way it is written (`1` and `1.0`): the runs of a value listed twice would be one
/// run made twice, in one folder or in two of different names.
fn each_value_once(key: &str, values: &[toml::Value]) -> Result<(), String> {
    let same = |a: &toml::Value, b: &toml::Value| match (a, b) {
        // A whole number is the number a scene reads where a number is wanted.
        (&toml::Value::Integer(whole), &toml::Value::Float(x))
        | (&toml::Value::Float(x), &toml::Value::Integer(whole)) => whole as f64 == x,
        _ => a == b,
    };
    for (k, value) in values.iter().enumerate() {
        if let Some(twin) = values[..k].iter().find(|&v| same(v, value)) {
            let listed = if twin == value {
                format!("{value} is listed twice")
            } else {
                format!("{twin} and {value} are the same number")
            };
            return Err(format!("values.\"{key}\": {listed}: list each value once"));
        }
    }
    Ok(())
}

/// Every combination of the axes' values, the first axis varying slowest.
fn combinations(axes: &[(String, Vec<String>)]) -> Vec<Vec<(String, String)>> {
    let mut grid = vec![Vec::new()];
    for (key, values) in axes {
        grid = grid
            .into_iter()
            .flat_map(|partial: Vec<(String, String)>| {
                values.iter().map(move |v| {
                    let mut next = partial.clone();
                    next.push((key.clone(), v.clone()));
                    next
                })
            })
            .collect();
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_every_combination_first_key_slowest() {
        let axes = vec![
            ("a".to_owned(), vec!["1".to_owned(), "2".to_owned()]),
            (
                "b".to_owned(),
                vec!["x".to_owned(), "y".to_owned(), "z".to_owned()],
            ),
        ];
        let grid = combinations(&axes);
        assert_eq!(grid.len(), 6);
        assert_eq!(
            grid[0],
            vec![("a".into(), "1".into()), ("b".into(), "x".into())]
        );
        assert_eq!(
            grid[5],
            vec![("a".into(), "2".into()), ("b".into(), "z".into())]
        );
    }

    #[test]
    fn a_bad_value_list_is_named() {
        let file: SweepFile =
            toml::from_str("scenes = [\"pile\"]\n[values]\n\"contact.friction\" = 0.3\n").unwrap();
        let error = Plan::from_sweep(&file, Path::new("")).unwrap_err();
        assert!(error.contains("values.\"contact.friction\""), "{error}");
    }

    /// A value listed twice (or written twice as `1` and `1.0`), a scene listed twice, and two
    /// scene files of one name in two folders would each make one run twice (collected twice,
    /// or skipped as finished on a resume): a value is refused naming its key, a run naming
    /// both runs and their folder.
    #[test]
    fn two_runs_in_one_folder_are_refused() {
        let dir = std::env::temp_dir().join(format!("crumble-sweep-twins-{}", std::process::id()));
        for folder in ["a", "b"] {
            std::fs::create_dir_all(dir.join(folder)).unwrap();
            std::fs::copy(
                "assets/scenes/collision.toml",
                dir.join(folder).join("s.toml"),
            )
            .unwrap();
        }
        for (sweep, words) in [
            (
                "scenes = [\"collision\"]\n[values]\nseed = [1, 2, 1]\n",
                "values.\"seed\": 1 is listed twice: list each value once",
            ),
            (
                "scenes = [\"collision\"]\n[values]\n\"contact.friction\" = [0.5, 1, 1.0]\n",
                "values.\"contact.friction\": 1 and 1.0 are the same number: list each value once",
            ),
            (
                "scenes = [\"collision\", \"collision\"]\n[values]\n",
                "scene \"collision\" and scene \"collision\" would both run in runs/collision/base",
            ),
            (
                "scenes = [\"a/s.toml\", \"b/s.toml\"]\n[values]\n",
                "scene \"a/s.toml\" and scene \"b/s.toml\" would both run in runs/s/base",
            ),
        ] {
            let file: SweepFile = toml::from_str(sweep).unwrap();
            let error = Plan::from_sweep(&file, &dir).unwrap_err();
            assert!(error.contains(words), "{error}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A grid that sweeps a fidelity preset and the time step it would replace is refused
    /// before anything runs, naming both keys: each run would keep only one of them.
    #[test]
    fn a_grid_of_keys_that_replace_each_other_is_refused() {
        let file: SweepFile = toml::from_str(
            "scenes = [\"paper-b-small\"]\n[values]\n\"time.dt_fraction\" = [0.3, 0.5]\n\
             fidelity = [\"draft\"]\n",
        )
        .unwrap();
        let error = Plan::from_sweep(&file, Path::new("")).unwrap_err();
        assert!(
            error.contains("time.dt_fraction and fidelity are both set"),
            "{error}"
        );
    }
}
