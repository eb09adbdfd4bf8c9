//! Changing a scene's values before it is built: `bonds.tensile_strength = 4.4e6`, given on
//! the command line (`crumble run … --set KEY=VALUE`) or by the viewer's scene panel. The
//! changed text is then built and checked like any scene, so a bad value is reported with the
//! field it names.

use super::source::{FieldPath, Segment};

/// Sets the value at `path` of a scene's TOML table, creating missing tables on the way;
/// refuses a path through a value that is not a table, an index past the end of an array, or
/// a path that does not end in a key.
pub fn set(table: &mut toml::Table, path: &FieldPath, value: toml::Value) -> Result<(), String> {
    let (parent, key) = containing_table(table, &path.0).map_err(|why| format!("{path}: {why}"))?;
    parent.insert(key.to_owned(), value);
    Ok(())
}

/// Removes the value at `path`, if there is one.
pub fn remove(table: &mut toml::Table, path: &FieldPath) {
    if let Ok((parent, key)) = containing_table(table, &path.0) {
        parent.remove(key);
    }
}

/// Parses a dotted field path such as `contact.friction` or `generate[0].count`.
pub fn parse_path(text: &str) -> Result<FieldPath, String> {
    let mut path = FieldPath::default();
    for part in text.trim().split('.') {
        let (name, index) = match part.split_once('[') {
            None => (part, None),
            Some((name, rest)) => {
                let index = rest
                    .strip_suffix(']')
                    .and_then(|k| k.parse().ok())
                    .ok_or_else(|| format!("`{part}` is not name[index]"))?;
                (name, Some(index))
            }
        };
        if name.trim().is_empty() {
            return Err(format!(
                "`{text}` is not a field path (e.g. contact.friction)"
            ));
        }
        path = path.field(name.trim());
        if let Some(index) = index {
            path = path.index(index);
        }
    }
    Ok(path)
}

/// Parses `KEY=VALUE` into the path and a TOML value: a number, boolean, array or quoted
/// string as in TOML; anything else is taken as a bare string.
pub fn parse_assignment(text: &str) -> Result<(FieldPath, toml::Value), String> {
    let Some((key, value)) = text.split_once('=') else {
        return Err(format!(
            "`{text}` is not KEY=VALUE (e.g. contact.friction=0.3)"
        ));
    };
    let value = value.trim();
    let parsed = toml::from_str::<toml::Table>(&format!("value = {value}"))
        .ok()
        .and_then(|mut t| t.remove("value"))
        .unwrap_or_else(|| toml::Value::String(value.to_owned()));
    Ok((parse_path(key)?, parsed))
}

/// The time step's keys: a scene gives `time.dt` or `time.dt_fraction`, and a fidelity preset
/// (`fidelity`) replaces either as the scene is built.
const TIME_STEP: [&str; 2] = ["dt", "dt_fraction"];

/// Keys that only one bond model reads: setting `bonds.model` to another removes them, so
/// that `--set bonds.model="bond-only"` on a parallel-bond scene switches the model instead
/// of reporting the parallel bond's own keys as misplaced.
const PARALLEL_ONLY: [&str; 2] = ["patch_fraction", "glue_stiffness"];

/// Whether `path` is one of the time step's keys (`time.dt`, `time.dt_fraction`).
fn sets_time_step(path: &FieldPath) -> bool {
    TIME_STEP
        .iter()
        .any(|key| *path == FieldPath::key("time").field(key))
}

/// The keys that setting `path` to `value` removes, so that the value set is the one used:
/// a time step key removes the other and the scene's fidelity preset (`--set
/// time.dt_fraction=0.5` on a scene that gives `time.dt`, or names a preset, replaces it),
/// and `bonds.model = "bond-only"` the parallel bond's keys ([`PARALLEL_ONLY`]). The
/// command line and the viewer's scene panel both follow it.
pub fn replaced_by(path: &FieldPath, value: &toml::Value) -> Vec<FieldPath> {
    let time = FieldPath::key("time");
    let bonds = FieldPath::key("bonds");
    if sets_time_step(path) {
        TIME_STEP
            .iter()
            .map(|key| time.field(key))
            .filter(|other| other != path)
            .chain([FieldPath::key("fidelity")])
            .collect()
    } else if *path == bonds.field("model") && value.as_str() == Some("bond-only") {
        PARALLEL_ONLY.iter().map(|key| bonds.field(key)).collect()
    } else {
        Vec::new()
    }
}

/// Two assignments of one list that contradict each other, whatever their order: the first
/// (by index) that replaces ([`replaced_by`]) a key another of them sets, and that key.
/// `time.dt_fraction` beside `fidelity` is one: the scene would keep whichever came last, and
/// the other would be dropped without a word.
pub fn contradiction(assignments: &[(FieldPath, toml::Value)]) -> Option<(usize, &FieldPath)> {
    assignments
        .iter()
        .enumerate()
        .find_map(|(k, (path, value))| {
            let replaced = replaced_by(path, value);
            assignments
                .iter()
                .map(|(other, _)| other)
                .find(|other| replaced.contains(other))
                .map(|other| (k, other))
        })
}

/// `text` (a scene's TOML) with every assignment applied in turn, as TOML text again; each
/// first removes what it replaces ([`replaced_by`]). Refuses two assignments that contradict
/// each other ([`contradiction`]).
pub fn apply(text: &str, assignments: &[(FieldPath, toml::Value)]) -> Result<String, String> {
    if let Some((k, other)) = contradiction(assignments) {
        let path = &assignments[k].0;
        return Err(format!(
            "{path} and {other} are both set, and {path} replaces {other}: give one of them"
        ));
    }
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("the scene is not TOML: {e}"))?;
    for (path, value) in assignments {
        for old in replaced_by(path, value) {
            remove(&mut table, &old);
        }
        set(&mut table, path, value.clone())?;
    }
    Ok(table.to_string())
}

/// The table holding the last key of `path` and that key, making the tables on the way if
/// missing (an array item must exist).
fn containing_table<'t, 'p>(
    table: &'t mut toml::Table,
    path: &'p [Segment],
) -> Result<(&'t mut toml::Table, &'p str), String> {
    match path {
        [Segment::Key(key)] => Ok((table, key)),
        [Segment::Key(key), Segment::Index(index), rest @ ..] => {
            let item = table
                .get_mut(key)
                .and_then(toml::Value::as_array_mut)
                .and_then(|items| items.get_mut(*index))
                .ok_or_else(|| format!("`{key}` has no item {index}"))?;
            let item = item
                .as_table_mut()
                .ok_or_else(|| format!("`{key}[{index}]` is a value, not a table"))?;
            containing_table(item, rest)
        }
        [Segment::Key(key), rest @ ..] => {
            let child = table
                .entry(key.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .ok_or_else(|| format!("`{key}` is a value, not a table"))?;
            containing_table(child, rest)
        }
        _ => Err("the path does not end in a key".to_owned()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assignment(text: &str) -> (FieldPath, toml::Value) {
        parse_assignment(text).unwrap()
    }

    #[test]
    fn values_parse_as_toml() {
        assert_eq!(assignment("a.b=4.4e6").1, toml::Value::Float(4.4e6));
        assert_eq!(assignment("a = 3").1, toml::Value::Integer(3));
        assert_eq!(assignment("a=true").1, toml::Value::Boolean(true));
        assert_eq!(
            assignment("a=centroid").1,
            toml::Value::String("centroid".into())
        );
        assert_eq!(
            assignment("generate[0].count=1").0,
            FieldPath::key("generate").index(0).field("count")
        );
        assert!(parse_assignment("no equals sign").is_err());
    }

    #[test]
    fn nested_fields_and_array_items_are_set_and_removed() {
        let text = "seed = 1\n[contact]\nfriction = 0.5\n[[generate]]\ncount = 10\n";
        let changed = apply(
            text,
            &[
                assignment("contact.friction=0.3"),
                assignment("generate[0].count=25"),
                assignment("biaxial.confining_stress=1e6"),
            ],
        )
        .unwrap();
        let mut table: toml::Table = changed.parse().unwrap();
        assert_eq!(table["contact"]["friction"].as_float(), Some(0.3));
        assert_eq!(table["generate"][0]["count"].as_integer(), Some(25));
        assert_eq!(table["biaxial"]["confining_stress"].as_float(), Some(1e6));
        assert_eq!(table["seed"].as_integer(), Some(1));
        remove(&mut table, &FieldPath::key("contact").field("friction"));
        assert!(table["contact"].get("friction").is_none());
    }

    /// Switching a parallel-bond scene to bond-only bonds drops the parallel bond's keys (the
    /// scene then builds), and keeps them for any other assignment.
    #[test]
    fn bond_only_drops_the_parallel_keys() {
        let (origin, text) = crate::scene::read("paper-b-small").unwrap();
        let switched = apply(&text, &[assignment("bonds.model=\"bond-only\"")]).unwrap();
        let table: toml::Table = switched.parse().unwrap();
        for key in PARALLEL_ONLY {
            assert!(table["bonds"].get(key).is_none(), "{key} left in");
        }
        assert!(crate::scene::from_toml(&origin, &switched).is_ok());
        let kept = apply(&text, &[assignment("bonds.friction=1.0")]).unwrap();
        let table: toml::Table = kept.parse().unwrap();
        assert!(table["bonds"].get("patch_fraction").is_some());
    }

    /// Assignments that replace each other contradict, in either order, and are refused naming
    /// both; the same key twice does not (the last is kept), nor two keys that replace nothing.
    #[test]
    fn assignments_that_replace_each_other_are_refused() {
        let list = |texts: &[&str]| texts.iter().map(|t| assignment(t)).collect::<Vec<_>>();
        for texts in [
            ["fidelity=\"draft\"", "time.dt_fraction=0.3"],
            ["time.dt=1e-5", "fidelity=\"draft\""],
            ["time.dt=1e-5", "time.dt_fraction=0.3"],
            ["bonds.patch_fraction=0.5", "bonds.model=\"bond-only\""],
        ] {
            let error = apply("seed = 1\n", &list(&texts)).unwrap_err();
            let keys = texts.map(|t| t.split('=').next().unwrap());
            assert!(
                keys.iter().all(|key| error.contains(key)),
                "{texts:?}: {error}"
            );
        }
        for texts in [
            ["time.dt_fraction=0.1", "time.dt_fraction=0.3"],
            ["fidelity=\"draft\"", "contact.friction=0.3"],
            ["bonds.patch_fraction=0.5", "bonds.model=\"parallel\""],
        ] {
            assert_eq!(contradiction(&list(&texts)), None, "{texts:?}");
        }
        let kept = apply(
            "seed = 1\n",
            &list(&["time.dt_fraction=0.1", "time.dt_fraction=0.3"]),
        );
        let table: toml::Table = kept.unwrap().parse().unwrap();
        assert_eq!(table["time"]["dt_fraction"].as_float(), Some(0.3));
    }

    #[test]
    fn impossible_paths_are_refused_with_the_path() {
        let text = "seed = 1\n[[generate]]\ncount = 10\n";
        for bad in ["seed.x=1", "generate[3].count=1", "seed[0]=1"] {
            let error = apply(text, &[assignment(bad)]).unwrap_err();
            let key = bad.split('=').next().unwrap();
            let shown = parse_path(key).unwrap().to_string();
            assert!(error.contains(&shown), "{bad}: {error}");
        }
        assert!(parse_assignment("a..b=1").is_err());
        assert!(parse_assignment("a[x]=1").is_err());
    }
}
