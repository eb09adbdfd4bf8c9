//! Changing a scene's values before it is built: `bonds.tensile_strength = 4.4e6`, given on
//! the command line (`crumble run … --set KEY=VALUE`) or by the viewer's scene panel. The
//! changed text is then built and checked like any scene, so a bad value is reported with the
//! field it names.

/// Sets the value at a dotted `path` of a scene's TOML table (`biaxial.confining_stress`,
/// `generate[0].count`), creating missing tables; refuses a path through a value that is
/// not a table or an index past the end of an array.
pub fn set(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.trim().is_empty()) {
        return Err(format!(
            "`{path}` is not a field path (e.g. contact.friction)"
        ));
    }
    let (last, parents) = keys.split_last().expect("split gives at least one key");
    let mut current = table;
    for key in parents {
        current = child_table(current, key).map_err(|why| format!("{path}: {why}"))?;
    }
    let (name, index) = split_index(last).map_err(|why| format!("{path}: {why}"))?;
    match index {
        None => {
            current.insert(name.to_owned(), value);
        }
        Some(k) => match current.get_mut(name) {
            Some(toml::Value::Array(items)) if k < items.len() => items[k] = value,
            _ => return Err(format!("{path}: `{name}` has no item {k}")),
        },
    }
    Ok(())
}

/// Parses `KEY=VALUE` into the path and a TOML value: a number, boolean, array or quoted
/// string as in TOML; anything else is taken as a bare string.
pub fn parse_assignment(text: &str) -> Result<(String, toml::Value), String> {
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
    Ok((key.trim().to_owned(), parsed))
}

/// `text` (a scene's TOML) with every assignment applied, as TOML text again.
pub fn apply(text: &str, assignments: &[(String, toml::Value)]) -> Result<String, String> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("the scene is not TOML: {e}"))?;
    for (path, value) in assignments {
        set(&mut table, path, value.clone())?;
    }
    Ok(table.to_string())
}

/// The table under `key` (`key` or `key[k]` for an array of tables), created if missing.
fn child_table<'t>(table: &'t mut toml::Table, key: &str) -> Result<&'t mut toml::Table, String> {
    let (name, index) = split_index(key)?;
    let entry = table
        .entry(name.to_owned())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let entry = match (entry, index) {
        (toml::Value::Array(items), Some(k)) => items
            .get_mut(k)
            .ok_or_else(|| format!("`{name}` has no item {k}"))?,
        (entry, None) => entry,
        (_, Some(k)) => return Err(format!("`{name}` is not a list, so it has no item {k}")),
    };
    entry
        .as_table_mut()
        .ok_or_else(|| format!("`{name}` is a value, not a table"))
}

/// Splits `name[k]` into the name and the index (none without brackets).
fn split_index(key: &str) -> Result<(&str, Option<usize>), String> {
    let key = key.trim();
    match key.split_once('[') {
        None => Ok((key, None)),
        Some((name, rest)) => {
            let index = rest
                .strip_suffix(']')
                .and_then(|k| k.parse().ok())
                .ok_or_else(|| format!("`{key}` is not name[index]"))?;
            Ok((name, Some(index)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assignment(text: &str) -> (String, toml::Value) {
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
        assert!(parse_assignment("no equals sign").is_err());
    }

    #[test]
    fn nested_fields_and_array_items_are_set() {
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
        let table: toml::Table = changed.parse().unwrap();
        assert_eq!(table["contact"]["friction"].as_float(), Some(0.3));
        assert_eq!(table["generate"][0]["count"].as_integer(), Some(25));
        assert_eq!(table["biaxial"]["confining_stress"].as_float(), Some(1e6));
        assert_eq!(table["seed"].as_integer(), Some(1));
    }

    #[test]
    fn impossible_paths_are_refused_with_the_path() {
        let text = "seed = 1\n[[generate]]\ncount = 10\n";
        for bad in ["seed.x=1", "generate[3].count=1", "a..b=1", "seed[0]=1"] {
            let error = apply(text, &[assignment(bad)]).unwrap_err();
            assert!(
                error.contains(bad.split('=').next().unwrap()),
                "{bad}: {error}"
            );
        }
    }
}
