//! Scene files: every kind of mistake gets its own message, naming the field and its line, and
//! all mistakes of a file are listed together. The presets are valid.

use crumble::scene::{self, SceneError, presets};

/// A square body at the origin, to make a scene valid apart from the field under test.
const SQUARE: &str = "[[bodies]]\nvertices = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]]\n";

fn problems(text: &str) -> SceneError {
    match scene::from_toml("test.toml", text) {
        Ok(_) => panic!("the scene should have been rejected:\n{text}"),
        Err(error) => error,
    }
}

/// Asserts that the error has a problem at `path`, on `line`, whose message contains `words`.
fn assert_problem(error: &SceneError, path: &str, line: usize, words: &str) {
    let found = error.problems.iter().any(|p| {
        p.path.to_string() == path
            && p.location.map(|l| l.0) == Some(line)
            && p.message.contains(words)
    });
    assert!(
        found,
        "no problem at {path} (line {line}) saying {words:?} in:\n{error}"
    );
}

#[test]
fn unknown_keys_are_all_listed_at_their_lines() {
    let text = format!("gravty = true\n[contact]\nfrcition = 0.3\n{SQUARE}colour = \"red\"\n");
    let error = problems(&text);
    assert_problem(&error, "gravty", 1, "unknown key");
    assert_problem(&error, "contact.frcition", 3, "unknown key");
    assert_problem(&error, "bodies[0].colour", 6, "unknown key");
    assert_eq!(error.problems.len(), 3, "{error}");
}

#[test]
fn non_convex_polygon() {
    let error = problems("[[bodies]]\nvertices = [[0, 0], [2, 0], [1, 0.5], [1, 2]]\n");
    assert_problem(&error, "bodies[0].vertices", 2, "not convex at vertex 2");
}

#[test]
fn collinear_vertex() {
    let error = problems("[[bodies]]\nvertices = [[0, 0], [1, 0], [2, 0], [1, 1]]\n");
    assert_problem(&error, "bodies[0].vertices", 2, "vertex 1 is collinear");
}

#[test]
fn zero_area_polygon() {
    let error = problems("[[bodies]]\nvertices = [[0, 0], [1, 1], [2, 2]]\n");
    assert_problem(&error, "bodies[0].vertices", 2, "zero area");
}

#[test]
fn clockwise_polygon() {
    let error = problems("[[bodies]]\nvertices = [[0, 0], [0, 1], [1, 1], [1, 0]]\n");
    assert_problem(&error, "bodies[0].vertices", 2, "clockwise");
}

#[test]
fn too_few_vertices() {
    let error = problems("[[bodies]]\nvertices = [[0, 0], [1, 0]]\n");
    assert_problem(&error, "bodies[0].vertices", 2, "at least 3 vertices");
}

#[test]
fn zero_or_negative_stiffness() {
    let text = format!("[contact]\nnormal_stiffness = 0.0\ntangential_stiffness = -2e7\n{SQUARE}");
    let error = problems(&text);
    assert_problem(
        &error,
        "contact.normal_stiffness",
        2,
        "must be a positive number, got 0",
    );
    assert_problem(
        &error,
        "contact.tangential_stiffness",
        3,
        "must be a positive number, got -20000000",
    );
}

/// Springs so stiff that the critical step k/m underflows to 0 s (ω² overflows): the scene is
/// refused at its time step, naming the stiffness, not run with dt = 0.
#[test]
fn a_stiffness_that_leaves_no_time_step_is_refused() {
    let text = format!("[contact]\nnormal_stiffness = 1e308\n[time]\ndt_fraction = 0.5\n{SQUARE}");
    let error = problems(&text);
    assert_problem(&error, "time.dt", 3, "no step can be taken");
    assert_problem(&error, "time.dt", 3, "contact.normal_stiffness = 1e308");
}

/// A number far from everyday sizes is quoted in exponent form, not as hundreds of digits.
#[test]
fn an_extreme_number_is_quoted_in_exponent_form() {
    let text = format!("[time]\ndt_fraction = 1e300\n[contact]\nfriction = -1e-300\n{SQUARE}");
    let error = problems(&text);
    assert_problem(&error, "time.dt_fraction", 2, "got 1e300");
    assert_problem(&error, "contact.friction", 4, "got -1e-300");
}

#[test]
fn zero_or_negative_density() {
    let error = problems(&format!("[material]\ndensity = -2500\n{SQUARE}"));
    assert_problem(&error, "material.density", 2, "positive");
}

#[test]
fn zero_thickness() {
    let error = problems(&format!("thickness = 0.0\n{SQUARE}"));
    assert_problem(&error, "thickness", 1, "positive");
}

#[test]
fn negative_friction() {
    let error = problems(&format!("[contact]\nfriction = -0.1\n{SQUARE}"));
    assert_problem(&error, "contact.friction", 2, "zero or positive");
}

#[test]
fn negative_wall_friction_and_zero_normal() {
    let text = format!(
        "[[walls]]\nname = \"floor\"\npoint = [0, 0]\nnormal = [0, 0]\nfriction = -1\n{SQUARE}"
    );
    let error = problems(&text);
    assert_problem(&error, "walls[0].normal", 4, "non-zero");
    assert_problem(&error, "walls[0].friction", 5, "zero or positive");
}

/// A body that starts more than half its radius deep in a wall, or in another body, would stop
/// the first step as if the contact were far too soft: the scene is refused at the body's
/// table, naming the wall or the other body. The 0.1 m square has the radius 0.0707 m, so
/// 0.06 m is too deep (area over chord: 0.1 × 0.06 / 0.1 into the floor; 0.06 × 0.08 / 0.1 =
/// 0.048 m into a second square moved by (0.04, 0.02)), and 0.02 m into the floor is not; a
/// wall of the biaxial box is named as the `[biaxial]` table's.
#[test]
fn a_body_that_starts_too_deep_in_a_wall_or_a_body_is_refused() {
    let floor = |height: f64| {
        format!("[[walls]]\nname = \"floor\"\npoint = [0, {height}]\nnormal = [0, 1]\n{SQUARE}")
    };
    let error = problems(&floor(0.06));
    assert_problem(
        &error,
        "bodies[0]",
        5,
        "body 0 (at [0.0500, 0.0500] m) starts 6.000e-2 m into the wall \"floor\" (of \
         walls[0]), more than half its radius 7.071e-2 m, which stops the first step",
    );
    scene::from_toml("test.toml", &floor(0.02)).expect("0.02 m is less than half the radius");
    let second =
        "[[bodies]]\nvertices = [[0.04, 0.02], [0.14, 0.02], [0.14, 0.12], [0.04, 0.12]]\n";
    let error = problems(&format!("{SQUARE}{second}"));
    assert_problem(
        &error,
        "bodies[0]",
        1,
        "body 0 (at [0.0500, 0.0500] m) starts overlapping body 1 of bodies[1] (at [0.0900, \
         0.0700] m) by 4.800e-2 m, more than half the smaller radius 7.071e-2 m",
    );
    // The biaxial box's walls are the `[biaxial]` table's: a box narrower than the grains'
    // region cuts the grains at its right wall.
    use crumble::scene::overrides;
    let (origin, text) = scene::read("paper-b-small").expect("preset");
    let narrow = overrides::apply(
        &text,
        &[overrides::parse_assignment("biaxial.width=3.5").expect("KEY=VALUE")],
    )
    .expect("a known key");
    let error = scene::from_toml(&origin, &narrow).expect_err("grains beyond the box");
    let problem = &error.problems[0];
    assert_eq!(problem.path.to_string(), "generate[0]", "{error}");
    assert!(
        problem
            .message
            .contains("into the wall \"right\" (of biaxial)"),
        "{error}"
    );
}

/// A body that starts in contact, less deeply than stops a step, is built with a note at its
/// table that says where and how deep (0.02 m of the 0.1 m square's 0.0707 m radius is 28 %,
/// into the floor; into a second square moved by (0.09, 0.02), the area 0.01 × 0.08 over the
/// chord √(0.01² + 0.08²) between the boundaries' crossings, 9.923e-3 m, 14 %) and counts the
/// other contacts; a scene whose bodies start apart, as every preset's do, has none.
#[test]
fn bodies_that_start_in_contact_are_noted() {
    let floor = "[[walls]]\nname = \"floor\"\npoint = [0, 0.02]\nnormal = [0, 1]\n";
    let resting = scene::from_toml("test.toml", &format!("{floor}{SQUARE}")).expect("it builds");
    assert_eq!(
        resting.notes,
        [
            "test.toml:5:1: bodies[0]: body 0 (at [0.0500, 0.0500] m) starts 2.000e-2 m into the \
             wall \"floor\" (of walls[0]), 28% of its radius: a contact at the start pushes its \
             bodies apart at once; place them clear if that is not meant"
        ]
    );
    let second =
        "[[bodies]]\nvertices = [[0.09, 0.02], [0.19, 0.02], [0.19, 0.12], [0.09, 0.12]]\n";
    let pair = scene::from_toml("test.toml", &format!("{SQUARE}{second}")).expect("it builds");
    assert_eq!(pair.notes.len(), 1);
    assert!(
        pair.notes[0].starts_with(
            "test.toml:1:1: bodies[0]: body 0 (at [0.0500, 0.0500] m) starts overlapping body 1 \
             of bodies[1] (at [0.1400, 0.0700] m) by 9.923e-3 m, 14% of the smaller radius: "
        ),
        "{:?}",
        pair.notes
    );
    let both =
        scene::from_toml("test.toml", &format!("{floor}{SQUARE}{second}")).expect("it builds");
    assert!(
        both.notes[0].contains("28% of its radius (2 contacts in all): "),
        "{:?}",
        both.notes
    );
    for preset in scene::presets::PRESETS {
        let built = scene::from_toml(preset.name, preset.text).expect("a preset builds");
        assert!(built.notes.is_empty(), "{}: {:?}", preset.name, built.notes);
    }
}

#[test]
fn dt_above_critical_is_rejected_with_the_ratio() {
    // The 0.1 m square of density 2500 kg/m³ (25 kg) with k = 2e7 N/m has
    // dt_crit = 2/√(2k·r²/I) = 2/√(6k/m) ≈ 9.13e-4 s; 1e-3 s is 1.10 × that.
    let error = problems(&format!("[time]\ndt = 1.0e-3\n{SQUARE}"));
    assert_problem(&error, "time.dt", 2, "1.10 × the critical step");
    assert!(error.to_string().contains("dt_crit"));
}

#[test]
fn dt_fraction_must_be_below_one() {
    let error = problems(&format!("[time]\ndt_fraction = 1.2\n{SQUARE}"));
    assert_problem(&error, "time.dt_fraction", 2, "strictly between 0 and 1");
}

#[test]
fn wrong_type_names_the_field() {
    let error = problems(&format!(
        "[contact]\nnormal_stiffness = \"stiff\"\n{SQUARE}"
    ));
    assert_problem(&error, "contact.normal_stiffness", 2, "invalid type");
}

#[test]
fn a_value_of_the_wrong_type_is_said_in_the_scene_formats_words() {
    // serde's own words would be "floating point `0.000…0001`" (three hundred digits),
    // "expected u64", "sequence" and "map".
    for (text, path, words) in [
        (
            "[output]\nevery = 1e-300\n",
            "output.every",
            "invalid type: the number 1e-300, expected a whole number, 0 or more",
        ),
        (
            "[output]\nevery = 1e2\n",
            "output.every",
            "invalid type: the number 100 written as a decimal, expected a whole number, 0 or \
             more: write it without a decimal point or an exponent, as 100",
        ),
        (
            "[output]\nevery = -4.0\n",
            "output.every",
            "invalid type: the number -4, expected a whole number, 0 or more",
        ),
        (
            "[output]\nevery = -4\n",
            "output.every",
            "invalid value: the whole number -4, expected a whole number, 0 or more",
        ),
        (
            "[contact]\nfriction = { a = 1 }\n",
            "contact.friction",
            "invalid type: a table, expected a number",
        ),
        (
            "[contact]\nfriction = [0.5]\n",
            "contact.friction",
            "invalid type: an array, expected a number",
        ),
        (
            "seed = 1\ncontact = 3\n",
            "contact",
            "invalid type: the whole number 3, expected a table",
        ),
        (
            "[contact]\nfriction = \"high\"\n",
            "contact.friction",
            "invalid type: the text \"high\", expected a number",
        ),
    ] {
        let error = problems(&format!("{text}{SQUARE}"));
        assert_problem(&error, path, 2, words);
        assert_eq!(error.problems.len(), 1, "{error}");
    }
}

/// The deserialiser stops at the first value of the wrong type; every one is reported all the
/// same, each at its line, with the unknown keys, and nothing else: a required field of the
/// wrong type (a wall's `point`) is not also said to be missing, and the wall after it, whose
/// place in its array the taking out of the first moved, is named by its place in the text.
#[test]
fn every_value_of_the_wrong_type_is_said_at_its_line() {
    let text = "seed = 1\n\
                [contact]\n\
                friction = \"x\"\n\
                [[walls]]\n\
                name = \"floor\"\n\
                point = [0.0, \"a\"]\n\
                normal = [0.0, 1.0]\n\
                [[walls]]\n\
                name = 5\n\
                point = [0.0, 0.0]\n\
                normal = [0.0, \"up\"]\n\
                [output]\n\
                every = \"often\"\n\
                colour = 3\n";
    let error = problems(&format!("{text}{SQUARE}"));
    assert_problem(
        &error,
        "contact.friction",
        3,
        "the text \"x\", expected a number",
    );
    assert_problem(
        &error,
        "walls[0].point[1]",
        6,
        "the text \"a\", expected a number",
    );
    assert_problem(
        &error,
        "walls[1].name",
        9,
        "the whole number 5, expected a string",
    );
    assert_problem(&error, "output.every", 13, "the text \"often\"");
    assert_problem(&error, "output.colour", 14, "unknown key");
    assert_eq!(error.problems.len(), 5, "{error}");
}

/// A value of the wrong type hides no other problem: the file is read again with that value
/// taken out (its field then holds its default), and every other field's value is checked in
/// the same pass, so a negative time step and a negative stiffness are said beside it, each at
/// its line, and nothing is said of the default read in its place.
#[test]
fn values_out_of_range_are_said_beside_values_of_the_wrong_type() {
    let text = format!(
        "[time]\ndt = -1.0\n[contact]\nfriction = \"a\"\nnormal_stiffness = -5.0\n{SQUARE}"
    );
    let error = problems(&text);
    assert_problem(&error, "time.dt", 2, "must be a positive number, got -1");
    assert_problem(
        &error,
        "contact.friction",
        4,
        "the text \"a\", expected a number",
    );
    assert_problem(&error, "contact.normal_stiffness", 5, "got -5");
    assert_eq!(error.problems.len(), 3, "{error}");
}

#[test]
fn toml_syntax_error_has_a_line() {
    let error = problems("[contact\nfriction = 0.5\n");
    assert_eq!(error.problems[0].location.map(|l| l.0), Some(1), "{error}");
    assert!(
        error.problems[0].message.contains("not valid TOML"),
        "{error}"
    );
}

#[test]
fn servo_wall_needs_a_loaded_length_and_span_names_must_exist() {
    let text = format!(
        "[[walls]]\nname = \"top\"\npoint = [0, 1]\nnormal = [0, -1]\nservo = {{ target_stress = 1e5, gain = 1e-6, max_speed = 0.1 }}\n\
         [[walls]]\nname = \"side\"\npoint = [0, 0]\nnormal = [1, 0]\nspan = [\"top\", \"bottom\"]\n{SQUARE}"
    );
    let error = problems(&text);
    assert_problem(&error, "walls[0].servo", 5, "loaded length");
    assert_problem(
        &error,
        "walls[1].span[1]",
        10,
        "no other wall named \"bottom\"",
    );
}

#[test]
fn generator_that_cannot_fit_says_how_many_fit() {
    let text = "[[generate]]\ncount = 100\nmin = [0, 0]\nmax = [0.1, 0.1]\nsize = [0.01, 0.02]\n";
    let error = problems(text);
    assert_problem(
        &error,
        "generate[0].count",
        2,
        "it holds 25 without overlap",
    );
}

/// A generator of more polygons than the engine is built for is refused before it places any,
/// however large its region: 10⁸ of them in a region that holds them took all of the memory
/// they were given before the scene could be refused. So is one of none.
#[test]
fn a_generator_of_none_or_of_too_many_polygons_is_refused_at_once() {
    for (count, words) in [
        ("0", "count must be from 1 to 1000000, got 0"),
        (
            "100000000",
            "count must be from 1 to 1000000, got 100000000",
        ),
    ] {
        let text = format!(
            "[[generate]]\ncount = {count}\nmin = [0, 0]\nmax = [1e6, 1e6]\nsize = [0.01, 0.02]\n"
        );
        assert_problem(&problems(&text), "generate[0].count", 2, words);
    }
}

/// A `[cutting]` table that cannot be used is refused before any grain is cut: with
/// `min_area_fraction = 0` and a billion pieces the cutting of the first grain did not end in
/// 30 s (every cut is then acceptable). A base is cut into at most 256 pieces.
#[test]
fn an_unusable_cutting_is_refused_before_any_grain_is_cut() {
    let text = "[material]\nbreakage = true\n\
                [cutting]\npieces = 1000000000\nmin_area_fraction = 0.0\n\
                [[generate]]\ncount = 20\nmin = [0, 0]\nmax = [1, 1]\nsize = [0.1, 0.2]\n";
    let error = problems(text);
    assert_problem(
        &error,
        "cutting.pieces",
        4,
        "pieces must be from 1 to 256, got 1000000000",
    );
    assert_problem(
        &error,
        "cutting.min_area_fraction",
        5,
        "strictly between 0 and 0.5, got 0",
    );
    assert_eq!(error.problems.len(), 2, "{error}");
}

#[test]
fn several_mistakes_are_reported_together_in_file_order() {
    let text = "thickness = -1\n[material]\ndensity = 0\n[contact]\nfriction = -1\n";
    let error = problems(text);
    let lines: Vec<usize> = error
        .problems
        .iter()
        .filter_map(|p| p.location.map(|l| l.0))
        .collect();
    assert!(lines.len() >= 3, "{error}");
    assert!(
        lines.windows(2).all(|w| w[0] <= w[1]),
        "not in file order: {error}"
    );
}

/// Every preset builds (the builder refuses a dt above the critical step), has bodies and a
/// description for `crumble presets`.
#[test]
fn every_preset_builds_with_bodies_and_a_description() {
    for preset in presets::PRESETS {
        let scene = scene::from_toml(preset.name, preset.text).unwrap_or_else(|e| panic!("{e}"));
        assert!(!scene.world.bodies().is_empty(), "{}", preset.name);
        assert!(
            !scene.description.is_empty(),
            "{} has no description",
            preset.name
        );
    }
}

#[test]
fn generated_polygons_do_not_overlap_and_follow_the_seed() {
    let text = "seed = 9\n[[generate]]\ncount = 200\nmin = [0, 0]\nmax = [0.5, 0.5]\nsize = [0.02, 0.03]\nvertices = [4, 8]\n";
    let a = scene::from_toml("a", text).expect("valid");
    let b = scene::from_toml("b", text).expect("valid");
    let c = scene::from_toml("c", &text.replace("seed = 9", "seed = 10")).expect("valid");
    let vertices = |s: &scene::Scene| {
        (0..s.world.bodies().len())
            .map(|k| s.world.body_vertices(k))
            .collect::<Vec<_>>()
    };
    assert_eq!(vertices(&a), vertices(&b), "same seed, same polygons");
    assert_ne!(vertices(&a), vertices(&c), "another seed, other polygons");
    let polygons = vertices(&a);
    for (i, p) in polygons.iter().enumerate() {
        assert!(crumble::sim::geometry::check_convex_polygon(p).is_ok());
        for q in &polygons[i + 1..] {
            assert!(
                crumble::sim::geometry::convex_overlap(p, q).is_none(),
                "generated polygons overlap"
            );
        }
    }
}

/// A fidelity preset replaces the scene's own time step by its fraction of dt_crit and scales
/// the biaxial strain rate, and the built scene's spec says which fraction it took. Draft never
/// takes a smaller step than the scene's own: on `paper-a-small` (its own an explicit
/// dt = 3.2e-4 s, 0.365 × dt_crit) it takes 0.6, on `paper-b-small` (its own 0.8) 0.8; balanced
/// and accurate take 0.5 and 0.1 on both; draft scales the strain rate by 2.5, the others by 1.
#[test]
fn fidelity_presets_set_the_time_step_and_strain_rate() {
    let expected = [
        (
            "paper-a-small",
            [
                ("draft", 0.6, 2.5),
                ("balanced", 0.5, 1.0),
                ("accurate", 0.1, 1.0),
            ],
        ),
        (
            "paper-b-small",
            [
                ("draft", 0.8, 2.5),
                ("balanced", 0.5, 1.0),
                ("accurate", 0.1, 1.0),
            ],
        ),
    ];
    for (name, presets) in expected {
        let (origin, text) = scene::read(name).expect("preset");
        let plain = scene::from_toml(&origin, &text).expect("valid");
        let plain_rate = plain.biaxial.as_ref().expect("biaxial").0.axial_strain_rate;
        for (fidelity, fraction, rate_factor) in presets {
            let with = format!("fidelity = \"{fidelity}\"\n{text}");
            let built = scene::from_toml(&origin, &with).expect("valid");
            let taken = built.world.dt_fraction();
            assert!(
                (taken - fraction).abs() < 1e-12,
                "{name} at {fidelity}: dt = {taken} × dt_crit, expected {fraction}"
            );
            assert_eq!(built.spec.time.dt, None, "{name} at {fidelity}");
            let recorded = built.spec.time.dt_fraction.expect("the preset's fraction");
            assert!(
                (recorded - fraction).abs() < 1e-12,
                "{name} at {fidelity}: {recorded}"
            );
            let rate = built.biaxial.as_ref().expect("biaxial").0.axial_strain_rate;
            assert!(
                (rate - plain_rate * rate_factor).abs() < 1e-15,
                "{name} at {fidelity}: strain rate {rate}"
            );
        }
    }
    let error = problems(&format!("fidelity = \"fast\"\n{SQUARE}"));
    assert_problem(&error, "fidelity", 1, "unknown variant");
}

/// A changed time step replaces a fidelity preset the scene names, as it replaces the scene's
/// own `time.dt`: on `paper-b-small` with `fidelity = "accurate"` (0.1 × dt_crit),
/// `time.dt_fraction = 0.3` is the step taken, and `time.dt` the one given; the strain rate is
/// then the scene's own. Another change keeps the preset.
#[test]
fn a_changed_time_step_replaces_the_scenes_fidelity_preset() {
    use crumble::scene::overrides;
    let (origin, text) = scene::read("paper-b-small").expect("preset");
    let named = format!("fidelity = \"accurate\"\n{text}");
    let with = |assignment: &str| {
        let changed = overrides::apply(
            &named,
            &[overrides::parse_assignment(assignment).expect("KEY=VALUE")],
        )
        .expect("a known key");
        scene::from_toml(&origin, &changed).expect("valid")
    };
    let fraction = with("time.dt_fraction=0.3");
    assert_eq!(fraction.spec.fidelity, None);
    assert!((fraction.world.dt_fraction() - 0.3).abs() < 1e-12);
    let step = with("time.dt=1e-5");
    assert_eq!(step.spec.fidelity, None);
    assert_eq!(step.world.params().dt, 1e-5);
    let other = with("contact.friction=0.4");
    assert_eq!(
        other.spec.fidelity,
        Some(crumble::scene::fidelity::Fidelity::Accurate)
    );
    assert!((other.world.dt_fraction() - 0.1).abs() < 1e-12);
}

/// The parallel bond's keys are checked where they stand: a patch fraction outside (0, 1], and
/// a failure criterion that is not one of the named ones (the message lists them).
#[test]
fn parallel_bond_keys_name_their_line() {
    let error = problems(&format!(
        "[material]\nbreakage = true\n[bonds]\nmodel = \"parallel\"\npatch_fraction = 1.5\n{SQUARE}"
    ));
    assert_problem(&error, "bonds.patch_fraction", 5, "(0, 1]");
    let error = problems(&format!(
        "[material]\nbreakage = true\n[bonds]\ncriterion = \"coulomb-jiont\"\n{SQUARE}"
    ));
    assert_problem(&error, "bonds.criterion", 4, "coulomb-joint");
}

/// `bonds.criterion = "coulomb-joint"` reaches every bond the cutting makes.
#[test]
fn coulomb_joint_criterion_reaches_the_bonds() {
    use crumble::scene::{FieldPath, overrides};
    use crumble::sim::FailureCriterion;
    let (origin, text) = scene::read("crush-single").expect("a preset");
    let criterion = FieldPath::key("bonds").field("criterion");
    let text = overrides::apply(
        &text,
        &[(
            criterion,
            toml::Value::from(FailureCriterion::CoulombJoint.name()),
        )],
    )
    .expect("a known key");
    let built = scene::from_toml(&origin, &text).expect("a valid scene");
    assert!(!built.world.bonds().is_empty());
    assert!(
        built
            .world
            .bonds()
            .iter()
            .all(|b| b.criterion == FailureCriterion::CoulombJoint)
    );
}

/// The byte ranges of the numbers in the values of `text`'s lines (outside comments and
/// quoted text): what a user is most likely to mistype.
fn numbers_in(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut numbers = Vec::new();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        let Some(equals) = line.find('=') else {
            line_start += line.len();
            continue;
        };
        let bytes = line.as_bytes();
        let (mut k, mut quoted) = (equals + 1, false);
        while k < bytes.len() {
            let c = bytes[k];
            let starts = c.is_ascii_digit()
                || (c == b'-' && bytes.get(k + 1).is_some_and(u8::is_ascii_digit));
            let after_word =
                k > 0 && (bytes[k - 1].is_ascii_alphanumeric() || bytes[k - 1] == b'_');
            if c == b'"' {
                quoted = !quoted;
            } else if c == b'#' && !quoted {
                break;
            } else if starts && !quoted && !after_word {
                let end = (k + 1..bytes.len())
                    .find(|&e| !(bytes[e].is_ascii_alphanumeric() || b".+-_".contains(&bytes[e])))
                    .unwrap_or(bytes.len());
                numbers.push(line_start + k..line_start + end);
                k = end;
                continue;
            }
            k += 1;
        }
        line_start += line.len();
    }
    numbers
}

/// User input never panics the program: every number of every preset replaced, one at a
/// time, by each of a few hostile values (0, −1, 1e308, −1e−300, NaN, infinity, a text, an
/// array) gives a scene that builds and takes its first steps, or is refused with every
/// problem located at a line of the file. (Over 3,000 scenes from today's presets; a panic
/// fails the test with the scene's change named.)
#[test]
fn every_number_of_the_presets_made_hostile_is_built_or_refused_never_a_panic() {
    const HOSTILE: [&str; 8] = ["0", "-1", "1e308", "-1e-300", "nan", "inf", "\"x\"", "[]"];
    let mut built = 0;
    let mut refused = 0;
    for preset in presets::PRESETS {
        let numbers = numbers_in(preset.text);
        assert!(
            numbers.len() >= 5,
            "{}: {} numbers found",
            preset.name,
            numbers.len()
        );
        for range in numbers {
            let line = preset.text[..range.start].matches('\n').count() + 1;
            for value in HOSTILE {
                let text = format!(
                    "{}{value}{}",
                    &preset.text[..range.start],
                    &preset.text[range.end..]
                );
                let change = format!(
                    "{} line {line}: {} replaced by {value}",
                    preset.name,
                    &preset.text[range.clone()]
                );
                let outcome = std::panic::catch_unwind(|| {
                    let scene = scene::from_toml("hostile.toml", &text)?;
                    let mut simulation = crumble::simulation::Simulation::new(&scene);
                    for _ in 0..3 {
                        // A run that stops (unstable, done) has said why: not a panic.
                        if simulation.advance().is_err() {
                            break;
                        }
                    }
                    Ok::<(), SceneError>(())
                });
                match outcome {
                    Err(_) => panic!("{change}: panicked"),
                    Ok(Ok(())) => built += 1,
                    Ok(Err(error)) => {
                        refused += 1;
                        assert!(
                            error.problems.iter().all(|p| p.location.is_some()),
                            "{change}: a problem without a line in\n{error}"
                        );
                    }
                }
            }
        }
    }
    assert!(
        built > 100 && refused > 100,
        "{built} built, {refused} refused"
    );
}
