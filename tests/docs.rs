//! The documents a newcomer reads first match the code: `docs/ARCHITECTURE.md` names every
//! source file and only files that exist, and the README lists the history columns of each
//! table in the table's order.

use std::path::Path;

use crumble::analysis::biaxial;
use crumble::analysis::record::world_columns;
use crumble::scene;

fn read(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).expect(path)
}

/// The README with every run of white space (line breaks included) one space.
fn readme() -> String {
    read("README.md")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// Every `.rs` file under `src/`, as a path relative to `src/` (`sim/world.rs`).
fn source_files() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    let mut folders = vec![root.clone()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).expect("src") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let relative = path.strip_prefix(&root).expect("under src");
                files.push(relative.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    files.sort();
    files
}

/// Each source file is named in `docs/ARCHITECTURE.md`: as its path (`src/main.rs`,
/// `src/simulation.rs`) or, within its module's paragraph (`**`sim` — …**`), by its file
/// name (a `mod.rs` by the paragraph itself). And every `src/…` path the document names
/// exists.
#[test]
fn architecture_names_every_source_file_and_no_missing_one() {
    let text = read("docs/ARCHITECTURE.md");
    let paragraphs: Vec<&str> = text.split("\n\n").collect();
    for file in source_files() {
        let named = match file.split_once('/') {
            None => text.contains(&format!("`src/{file}`")),
            // A module's `mod.rs` is the module its paragraph is about.
            Some((module, name)) => paragraphs.iter().any(|p| {
                p.starts_with(&format!("**`{module}` — "))
                    && (name == "mod.rs" || p.contains(&format!("`{name}`")))
            }),
        };
        assert!(named, "docs/ARCHITECTURE.md does not name src/{file}");
    }
    for (k, _) in text.match_indices("`src/") {
        let path: String = text[k + 1..]
            .chars()
            .take_while(|&c| c != '`' && c != ',' && c != ' ')
            .collect();
        if path.contains('<') || path.contains("::") {
            continue; // a pattern (`src/protocol/<name>.rs`) or an item
        }
        assert!(
            Path::new(env!("CARGO_MANIFEST_DIR")).join(&path).exists(),
            "docs/ARCHITECTURE.md names {path}, which does not exist"
        );
    }
}

/// The README's list of a biaxial history's columns is the biaxial table, in order.
#[test]
fn readme_lists_the_biaxial_columns_of_the_table() {
    let text = readme();
    let start = text
        .find("Its `history.csv` has the columns `")
        .expect("the biaxial columns in the README")
        + "Its `history.csv` has the columns `".len();
    let end = start + text[start..].find('`').expect("closing backtick");
    let listed: Vec<String> = text[start..end]
        .split(',')
        .map(|name| name.trim().to_owned())
        .collect();
    let table: Vec<String> = biaxial::columns()
        .iter()
        .map(|c| c.info.name.to_string())
        .collect();
    assert_eq!(listed, table);
}

/// The README's description of the history of a scene without a protocol matches the world's
/// table of a scene with a wall and bonds: the first six columns, the wall's four, then the
/// six of the breakage.
#[test]
fn readme_describes_the_world_columns_of_the_table() {
    let scene = scene::load("crush-single").expect("preset");
    assert!(!scene.world.bonds().is_empty() && !scene.world.walls().is_empty());
    let names: Vec<String> = world_columns(&scene.world)
        .iter()
        .map(|c| c.info.name.to_string())
        .collect();
    let walls = 4 * scene.world.walls().len();
    let text = readme();
    let first = names[..6].join(", ");
    assert!(
        text.contains(&format!("`history.csv` columns: `{first}`")),
        "{first}"
    );
    let wall = &scene.world.walls()[0].name;
    let quantities: Vec<String> = names[6..10]
        .iter()
        .map(|n| n.trim_start_matches(&format!("wall_{wall}")).to_owned())
        .collect();
    assert!(
        text.contains(&format!("`wall_<name>{}`", quantities.join(", "))),
        "{quantities:?}"
    );
    // With bonds, the bond and breakage columns; then, for every scene, the energy balance.
    let (last, bonded) = names[6 + walls..]
        .split_last()
        .expect("columns after the walls");
    let breakage = bonded.join(", ");
    assert!(text.contains(&format!("`{breakage}`")), "{breakage}");
    assert!(text.contains(&format!("and last `{last}`")), "{last}");
}

/// The reports in `docs/` written by hand: every other one is generated and names its commands.
const WRITTEN_BY_HAND: [&str; 2] = ["ARCHITECTURE", "contact-law"];

/// `docs/regenerate.py --list` finds the commands of every generated report in `docs/` (each
/// `.md` file but those written by hand), and among each report's commands one that writes it
/// (`docs/<name>.md`, or `--out docs/<name>`, which writes `docs/<name>.md`): the script
/// regenerates every report, and each by the command that wrote it.
#[test]
fn every_generated_report_is_listed_with_the_command_that_writes_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let output = std::process::Command::new("python3")
        .arg(root.join("docs/regenerate.py"))
        .arg("--list")
        .output()
        .expect("python3 runs docs/regenerate.py");
    assert!(output.status.success(), "{output:?}");
    let listing = String::from_utf8(output.stdout).expect("UTF-8");
    let mut listed: Vec<(String, Vec<String>)> = Vec::new();
    for line in listing.lines() {
        match line.strip_prefix("    ") {
            Some(command) => listed
                .last_mut()
                .expect("a report first")
                .1
                .push(command.into()),
            None => listed.push((line.trim_end_matches(".md").to_owned(), Vec::new())),
        }
    }
    let mut reports: Vec<String> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|entry| entry.expect("entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "md"))
        .map(|path| {
            path.file_stem()
                .expect("name")
                .to_string_lossy()
                .into_owned()
        })
        .filter(|name| !WRITTEN_BY_HAND.contains(&name.as_str()))
        .collect();
    reports.sort();
    let mut names: Vec<&String> = listed.iter().map(|(name, _)| name).collect();
    names.sort();
    assert_eq!(names, reports.iter().collect::<Vec<_>>());
    for (name, commands) in &listed {
        let writes = |command: &String| {
            command.contains(&format!("docs/{name}.md"))
                || command.contains(&format!("--out docs/{name} "))
                || command.ends_with(&format!("--out docs/{name}"))
        };
        assert!(commands.iter().any(writes), "{name}: {commands:?}");
    }
}
