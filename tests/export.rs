//! Exported frames, roses and ParaView files read back: the PNGs against committed golden
//! images, the SVGs' structure (viewBox, one group per layer, petals, the printed
//! anisotropies) and the VTK files parsed as XML (cell counts, fields, the collection's order).
//!
//! The golden images are in `tests/golden/`; `CRUMBLE_UPDATE_GOLDEN=1 cargo nextest run
//! --release --test export` writes them again (then look at them before committing).

use std::path::PathBuf;

use crumble::analysis::fabric::{Rose, rose};
use crumble::analysis::stress::contact_records;
use crumble::draw::plot::{Abscissa, Corner, PLOT_KINDS, abscissa_of, legend_corner};
use crumble::draw::rose::DEFAULT_BINS;
use crumble::draw::{DrawList, Extent, Layers};
use crumble::export::frame::{self, FrameOptions, FrameView, PixelTransform};
use crumble::export::roses::{self, RoseCaption};
use crumble::export::svg;
use crumble::export::vtk::{self, DataSet, VtkSeries};
use crumble::scene;
use crumble::simulation::Simulation;
use glam::DVec2;

/// The RGBA pixels of a PNG and its size.
struct Pixels {
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

impl Pixels {
    /// Decodes `png` (with the rasteriser's own decoder).
    fn decode(png: &[u8]) -> Self {
        let pixmap = resvg::tiny_skia::Pixmap::decode_png(png).expect("a PNG");
        Self {
            width: pixmap.width(),
            height: pixmap.height(),
            rgba: pixmap.data().to_vec(),
        }
    }
}

/// `simulation` after `steps` more steps.
fn stepped(mut simulation: Simulation, steps: u64) -> Simulation {
    for _ in 0..steps {
        simulation.advance().unwrap();
    }
    simulation
}

/// The crush-single preset stepped until its particle has split into at least two fragments
/// (so that a frame shows fragments and break markers).
fn crushed() -> Simulation {
    let scene = scene::load("crush-single").unwrap();
    let mut simulation = Simulation::new(&scene);
    while simulation.world.clusters().count() < 2 {
        simulation.advance().unwrap();
        assert!(!simulation.finished(), "crush-single ended before it broke");
    }
    simulation
}

/// paper-b-small after 2000 steps of compaction with friction 0.5 (the preset compacts
/// without friction, which leaves no tangential forces to draw): some 200 contacts.
fn compacting() -> Simulation {
    stepped(
        paper_b_small_with(&["biaxial.compaction_friction=0.5"]),
        2000,
    )
}

/// paper-b-small at step 0 with the `--set`-style `assignments` applied.
fn paper_b_small_with(assignments: &[&str]) -> Simulation {
    let (origin, text) = scene::read("paper-b-small").unwrap();
    let assignments: Vec<_> = assignments
        .iter()
        .map(|a| scene::overrides::parse_assignment(a).unwrap())
        .collect();
    let text = scene::overrides::apply(&text, &assignments).unwrap();
    Simulation::new(&scene::from_toml(&origin, &text).unwrap())
}

/// Its roses.
fn rose_of(simulation: &Simulation) -> Rose {
    rose(&contact_records(&simulation.world), DEFAULT_BINS)
}

/// Compares `png` with the golden image `name` (or writes it with CRUMBLE_UPDATE_GOLDEN=1).
/// Tolerance: the same size, at most 0.01 % of the channel values off by more than 8 (of 255)
/// and a mean absolute difference below 0.05, so that a changed shape, colour or text fails
/// (one missing bond mark, 2 px × 100 px, is some 0.04 % of the frame's values) while a
/// rasteriser's rounding on another platform passes. On the machine that wrote the image the
/// bytes are equal.
fn assert_matches_golden(png: &[u8], name: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    if std::env::var_os("CRUMBLE_UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, png).unwrap();
    }
    let golden = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (write it with CRUMBLE_UPDATE_GOLDEN=1)",
            path.display()
        )
    });
    let (new, old) = (Pixels::decode(png), Pixels::decode(&golden));
    assert_eq!(
        (new.width, new.height),
        (old.width, old.height),
        "{name}: size"
    );
    let differences: Vec<u8> = new
        .rgba
        .iter()
        .zip(&old.rgba)
        .map(|(a, b)| a.abs_diff(*b))
        .collect();
    let large = differences.iter().filter(|&&d| d > 8).count();
    let mean = differences.iter().map(|&d| f64::from(d)).sum::<f64>() / differences.len() as f64;
    let written = std::env::temp_dir().join(format!("crumble-new-{name}"));
    let _ = std::fs::write(&written, png);
    assert!(
        large as f64 <= 1e-4 * differences.len() as f64 && mean < 0.05,
        "{name}: {large} channel values differ by more than 8, mean difference {mean:.3}; \
         the new image is {}",
        written.display()
    );
}

#[test]
fn a_frame_with_breakage_as_png_matches_its_golden_image() {
    let simulation = crushed();
    let list = DrawList::of_world(&simulation.world, &Layers::ALL, Some(0));
    let options = FrameOptions {
        width: 800,
        height: 480,
        caption: Some(format!("step {}", simulation.world.step_count())),
        ..FrameOptions::default()
    };
    let png = frame::to_png(&list, &Layers::ALL, &options).unwrap();
    let pixels = Pixels::decode(&png);
    assert_eq!((pixels.width, pixels.height), (800, 480));
    assert_matches_golden(&png, "frame-crush-single.png");
}

#[test]
fn a_rose_png_matches_its_golden_image() {
    let simulation = compacting();
    let caption = RoseCaption {
        step: simulation.world.step_count(),
        stage: simulation.stage().map(|s| s.name()),
    };
    let png = roses::to_png(&rose_of(&simulation), &caption).unwrap();
    let pixels = Pixels::decode(&png);
    assert_eq!((pixels.width, pixels.height), roses::SIZE);
    assert_matches_golden(&png, "roses-paper-b-small.png");
}

/// The ids of the top-level groups of an SVG document, in order.
fn top_groups(svg: &str) -> Vec<String> {
    let document = roxmltree::Document::parse(svg).expect("the SVG is XML");
    document
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("g"))
        .map(|n| n.attribute("id").unwrap_or_default().to_owned())
        .collect()
}

#[test]
fn a_frame_svg_has_its_size_as_viewbox_and_one_group_per_layer() {
    let simulation = crushed();
    let world = &simulation.world;
    for (layers, selection) in [(Layers::default(), None), (Layers::ALL, Some(0))] {
        let list = DrawList::of_world(world, &layers, selection);
        let options = FrameOptions {
            width: 640,
            height: 400,
            ..FrameOptions::default()
        };
        let svg = frame::to_svg(&list, &layers, &options);
        let document = roxmltree::Document::parse(&svg).unwrap();
        let root = document.root_element();
        assert_eq!(root.attribute("viewBox"), Some("0 0 640 400"));
        assert_eq!(
            top_groups(&svg),
            frame::layer_groups(&list, &layers, &options)
        );
        let group = |id: &str| {
            root.children()
                .find(|n| n.attribute("id") == Some(id))
                .unwrap_or_else(|| panic!("no group {id}"))
        };
        let count = |id: &str, tag: &str| {
            group(id)
                .descendants()
                .filter(|n| n.has_tag_name(tag))
                .count()
        };
        // One vector polygon per body, one line per wall and per bond mark.
        assert_eq!(count("particles", "polygon"), world.bodies().len());
        assert_eq!(count("walls", "line"), world.walls().len());
        let intact = world.bonds().iter().filter(|b| b.is_intact()).count();
        assert_eq!(count("bonds", "line"), intact);
        if layers.particle_ids {
            assert_eq!(count("particle-ids", "text"), world.bodies().len());
            assert_eq!(count("contact-normals", "line"), 3 * list.arrows.len());
            // The selected body and the rest of its particle are outlined on top.
            assert_eq!(count("selection", "polygon"), list.highlights.len());
        }
        // The legend lists the entries of the layers that are on.
        assert_eq!(
            count("legend", "text"),
            crumble::draw::legend(&layers).len()
        );
    }
}

#[test]
fn a_frame_of_a_region_shows_that_region_and_the_whole_scene_fits() {
    let simulation = crushed();
    let list = DrawList::of_world(&simulation.world, &Layers::default(), None);
    let extent = list.extent.unwrap();
    let (width, height) = (800.0, 500.0);
    let fit = FrameOptions {
        width: 800,
        height: 500,
        ..FrameOptions::default()
    };
    let layers = Layers::default();
    let t = PixelTransform::of(&list, &layers, &fit);
    for corner in [extent.min, extent.max] {
        let (x, y) = t.to_pixel(corner);
        assert!((-1e-9..=width + 1e-9).contains(&x), "{x}");
        assert!((-1e-9..=height + 1e-9).contains(&y), "{y}");
    }
    // A quarter of the scene around its centre: twice the scale of the fit.
    let half = 0.25 * extent.size();
    let region = FrameOptions {
        view: FrameView::Region(Extent {
            min: extent.centre() - half,
            max: extent.centre() + half,
        }),
        ..fit.clone()
    };
    let zoomed = PixelTransform::of(&list, &layers, &region);
    assert!((zoomed.scale / t.scale - 2.0).abs() < 1e-9);
    let middle = zoomed.to_pixel(extent.centre());
    assert_eq!(middle, t.to_pixel(extent.centre()));
    // The legend's column on the left and the footer are kept clear, so the scene's centre
    // is right of and above the frame's; without them it is the frame's.
    assert!(
        middle.0 > 0.5 * width + 100.0 && middle.1 < 0.5 * height,
        "{middle:?}"
    );
    let bare = FrameOptions {
        legend: false,
        scale_bar: false,
        ..region
    };
    assert_eq!(
        PixelTransform::of(&list, &layers, &bare).to_pixel(extent.centre()),
        (0.5 * width, 0.5 * height)
    );
}

#[test]
fn a_rose_svg_has_a_petal_pair_per_filled_bin_and_prints_the_anisotropies() {
    let simulation = compacting();
    let rose = rose_of(&simulation);
    assert!(rose.fabric.contacts > 20, "{}", rose.fabric.contacts);
    let caption = RoseCaption {
        step: simulation.world.step_count(),
        stage: Some("compaction"),
    };
    let svg = roses::to_svg(&rose, &caption);
    let document = roxmltree::Document::parse(&svg).unwrap();
    let (width, height) = roses::SIZE;
    assert_eq!(
        document.root_element().attribute("viewBox"),
        Some(format!("0 0 {width} {height}").as_str())
    );
    let texts: Vec<String> = document
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().to_owned())
        .collect();
    let fabric = rose.fabric;
    for printed in [
        format!("a = {:.3}", fabric.a),
        format!("a_n = {:.3}", fabric.a_n),
        format!("a_t = {:.3}", fabric.a_t),
    ] {
        assert!(texts.contains(&printed), "{printed} not in {texts:?}");
    }
    assert!(
        texts[0].contains(&format!("step {}", caption.step)) && texts[0].contains("compaction"),
        "{}",
        texts[0]
    );
    let filled = |values: &[f64]| values.iter().filter(|v| v.abs() > 0.0).count();
    for (id, values) in [
        ("rose-normals", &rose.normal_fraction),
        ("rose-normal-force", &rose.mean_fn),
        ("rose-tangential-force", &rose.mean_ft),
    ] {
        let diagram = document
            .descendants()
            .find(|n| n.attribute("id") == Some(id))
            .unwrap_or_else(|| panic!("no {id}"));
        let petals = diagram
            .descendants()
            .find(|n| n.attribute("id") == Some("petals"))
            .unwrap();
        let polygons = petals
            .children()
            .filter(|n| n.has_tag_name("polygon"))
            .count();
        // A bin at θ is drawn at θ and θ + π.
        assert_eq!(polygons, 2 * filled(values), "{id}");
        let fit = diagram
            .descendants()
            .find(|n| n.attribute("id") == Some("fit"))
            .unwrap();
        assert_eq!(
            fit.children()
                .filter(|n| n.has_tag_name("polyline"))
                .count(),
            1
        );
    }
}

/// The cell data array `name` of a parsed `.vtp`, as numbers.
fn cell_array(document: &roxmltree::Document<'_>, name: &str) -> Vec<f64> {
    let array = document
        .descendants()
        .filter(|n| n.has_tag_name("CellData"))
        .flat_map(|n| n.children())
        .find(|n| n.attribute("Name") == Some(name))
        .unwrap_or_else(|| panic!("no cell array {name}"));
    array
        .text()
        .unwrap_or_default()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

/// The attribute `name` of the `<Piece>` as a number.
fn piece(document: &roxmltree::Document<'_>, name: &str) -> usize {
    document
        .descendants()
        .find(|n| n.has_tag_name("Piece"))
        .and_then(|n| n.attribute(name))
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn the_particles_vtp_has_a_polygon_per_body_with_its_fields() {
    let simulation = crushed();
    let world = &simulation.world;
    let mut bytes = Vec::new();
    vtk::write_particles(&mut bytes, world).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let document = roxmltree::Document::parse(&text).expect("the .vtp is XML");
    let n = world.bodies().len();
    assert_eq!(piece(&document, "NumberOfPolys"), n);
    let vertices: usize = world.bodies().iter().map(|b| b.local_vertices.len()).sum();
    assert_eq!(piece(&document, "NumberOfPoints"), vertices);
    for field in [
        "body",
        "base_particle",
        "cluster",
        "bond_state",
        "max_utilisation",
    ] {
        assert_eq!(cell_array(&document, field).len(), n, "{field}");
    }
    assert_eq!(cell_array(&document, "velocity").len(), 3 * n);
    let bases: Vec<f64> = world.bodies().iter().map(|b| f64::from(b.base)).collect();
    assert_eq!(cell_array(&document, "base_particle"), bases);
    let clusters = world.clusters();
    let distinct: std::collections::BTreeSet<u64> = cell_array(&document, "cluster")
        .iter()
        .map(|&c| c as u64)
        .collect();
    assert_eq!(distinct.len(), clusters.count());
    // The crushed particle has broken bonds: some bodies are cracked (2) or detached (3).
    let states = cell_array(&document, "bond_state");
    assert!(states.iter().any(|&s| s >= 2.0), "{states:?}");
    let broken: f64 = cell_array(&document, "broken_bonds").iter().sum();
    let broken_bonds = world.bonds().iter().filter(|b| !b.is_intact()).count();
    assert_eq!(
        broken,
        2.0 * broken_bonds as f64,
        "each broken bond has two ends"
    );
    let utilisation = cell_array(&document, "max_utilisation");
    assert!(utilisation.iter().all(|u| u.is_finite() && *u >= 0.0));
}

#[test]
fn the_links_vtp_has_a_line_per_bond_and_contact_with_forces() {
    let simulation = compacting();
    let world = &simulation.world;
    let mut bytes = Vec::new();
    vtk::write_links(&mut bytes, world).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let document = roxmltree::Document::parse(&text).expect("the .vtp is XML");
    let intact = world.bonds().iter().filter(|b| b.is_intact()).count();
    let contacts = world.contacts().len();
    let walls = world.wall_contacts().len();
    assert!(intact > 0 && contacts > 0 && walls > 0);
    let lines = intact + contacts + walls;
    assert_eq!(piece(&document, "NumberOfLines"), lines);
    assert_eq!(piece(&document, "NumberOfPoints"), 2 * lines);
    let kinds = cell_array(&document, "kind");
    let count = |kind: f64| kinds.iter().filter(|&&k| k == kind).count();
    assert_eq!(
        (count(0.0), count(1.0), count(2.0)),
        (intact, contacts, walls)
    );
    let normal = cell_array(&document, "normal_force");
    let expected: Vec<f64> = world.contacts().iter().map(|c| c.normal_force).collect();
    assert_eq!(&normal[intact..intact + contacts], expected.as_slice());
    assert_eq!(cell_array(&document, "tangential_force").len(), lines);
    assert_eq!(cell_array(&document, "utilisation").len(), lines);
}

#[test]
fn a_vtk_series_lists_its_files_in_order_in_the_pvd() {
    let folder = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("vtk-series");
    let _ = std::fs::remove_dir_all(&folder);
    let mut series = VtkSeries::new(&folder, 0).unwrap();
    let mut simulation = Simulation::new(&scene::load("paper-b-small").unwrap());
    let mut times = Vec::new();
    for _ in 0..3 {
        series.write(&simulation.world).unwrap();
        times.push((simulation.world.step_count(), simulation.world.time()));
        simulation = stepped(simulation, 25);
    }
    let listed = || {
        let text = std::fs::read_to_string(folder.join(VtkSeries::COLLECTION)).unwrap();
        let document = roxmltree::Document::parse(&text).expect("the .pvd is XML");
        document
            .descendants()
            .filter(|n| n.has_tag_name("DataSet"))
            .map(|n| DataSet {
                time: n.attribute("timestep").unwrap().parse().unwrap(),
                part: n.attribute("part").unwrap().parse().unwrap(),
                file: n.attribute("file").unwrap().to_owned(),
            })
            .collect::<Vec<_>>()
    };
    let data_sets = listed();
    let expected: Vec<DataSet> = times
        .iter()
        .flat_map(|&(step, time)| {
            [
                DataSet {
                    time,
                    part: 0,
                    file: format!("particles-{step}.vtp"),
                },
                DataSet {
                    time,
                    part: 1,
                    file: format!("links-{step}.vtp"),
                },
            ]
        })
        .collect();
    assert_eq!(data_sets, expected);
    for data_set in &data_sets {
        let file = std::fs::read_to_string(folder.join(&data_set.file)).unwrap();
        roxmltree::Document::parse(&file).expect("each listed file is XML");
    }
    // A series going on from step 25 in the same folder (a run resumed there) keeps the data
    // sets of step 0, to the bit of their times, and drops those of steps 25 and 50.
    let mut resumed = VtkSeries::new(&folder, 25).unwrap();
    resumed.write(&simulation.world).unwrap();
    let step = simulation.world.step_count();
    assert_eq!(step, 75);
    let mut kept = expected[..2].to_vec();
    for (part, file) in [
        (0, format!("particles-{step}.vtp")),
        (1, format!("links-{step}.vtp")),
    ] {
        let time = simulation.world.time();
        kept.push(DataSet { time, part, file });
    }
    assert_eq!(listed(), kept);
}

#[test]
fn exported_pngs_are_the_same_for_the_same_state() {
    let simulation = crushed();
    let list = DrawList::of_world(&simulation.world, &Layers::default(), None);
    let options = FrameOptions {
        width: 200,
        height: 150,
        ..FrameOptions::default()
    };
    let a = frame::to_png(&list, &Layers::default(), &options).unwrap();
    let b = frame::to_png(&list, &Layers::default(), &options).unwrap();
    assert_eq!(a, b);
    // And a different view gives a different picture.
    let moved = FrameOptions {
        view: FrameView::Region(Extent {
            min: DVec2::ZERO,
            max: DVec2::splat(0.01),
        }),
        ..options
    };
    assert_ne!(frame::to_png(&list, &Layers::default(), &moved).unwrap(), a);
}

/// How many points each polyline of an SVG document has, in order.
fn polyline_lengths<'a>(document: &'a roxmltree::Document) -> impl Iterator<Item = usize> + 'a {
    document
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| {
            n.attribute("points")
                .unwrap_or_default()
                .split_whitespace()
                .count()
        })
}

/// The viewer's exported plots of paper-b-small after 9000 steps (compaction, confinement and
/// the start of shear), against time: one SVG for each plot the history has columns for (a
/// biaxial history has no columns of the contact count and wall stress plots), each
/// titled, with the time axis named, a legend entry and a line of one point per history row
/// for each of its columns, and the three stages shaded, each named where its band is wide
/// enough. Against ε_a the axis is named so.
#[test]
fn the_history_plots_are_the_plot_panels_with_their_stages() {
    let simulation = stepped(
        Simulation::new(&scene::load("paper-b-small").unwrap()),
        9000,
    );
    let history = &simulation.history;
    let plots = svg::history_plots(history, &simulation.protocol, Abscissa::Time).unwrap();
    let ids: Vec<&str> = plots.iter().map(|(id, _)| *id).collect();
    assert_eq!(
        ids,
        [
            "sin-phi",
            "volumetric-strain",
            "coordination",
            "anisotropy",
            "broken-bonds",
            "kinetic-energy",
            "unbalanced-force"
        ]
    );
    let (_, sin_phi) = &plots[0];
    let document = roxmltree::Document::parse(sin_phi).unwrap();
    let texts: Vec<String> = document
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().trim().to_owned())
        .collect();
    for expected in [
        "sin φ",
        "t (s)",
        "contacts",
        "walls",
        "stress–force–fabric",
        "compaction",
        "shear",
    ] {
        assert!(
            texts.iter().any(|t| t == expected),
            "{expected} not in {texts:?}"
        );
    }
    // Confinement is a band too narrow at this scale for its name: shaded, not named.
    assert!(!texts.iter().any(|t| t == "confinement"), "{texts:?}");
    let bands = document
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("opacity") == Some("0.15"))
        .count();
    assert_eq!(bands, 3, "a shaded band for each stage");
    // Each line has a point per row (its legend sample has two).
    let rows = history.rows().len();
    assert!(rows > 80, "{rows} rows");
    let lines = polyline_lengths(&document)
        .filter(|&points| points == rows)
        .count();
    assert_eq!(lines, 3, "a line of {rows} points for each sin φ");
    let against_strain =
        svg::history_plots(history, &simulation.protocol, Abscissa::AxialStrain).unwrap();
    assert!(against_strain[0].1.contains("ε_a (%)"));
    // The kinetic energy, which falls by decades from compaction to confinement, is on a
    // logarithmic axis: its marks name powers of ten, and its line leaves out the rows of
    // zero energy (step 0's), which have no logarithm.
    let (_, energy) = plots
        .iter()
        .find(|(id, _)| *id == "kinetic-energy")
        .unwrap();
    let document = roxmltree::Document::parse(energy).unwrap();
    let texts: Vec<&str> = document
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(str::trim))
        .collect();
    assert!(
        texts.contains(&"kinetic energy (J, log scale)"),
        "{texts:?}"
    );
    let decades = texts
        .iter()
        .filter(|t| {
            t.strip_prefix("1e")
                .is_some_and(|k| k.parse::<i32>().is_ok())
        })
        .count();
    assert!(
        decades >= 3,
        "marks at three powers of ten or more: {texts:?}"
    );
    let energies = history.column("kinetic_energy").unwrap();
    let positive = energies.iter().filter(|&&e| e > 0.0).count();
    assert!(positive < rows, "step 0's row has no kinetic energy");
    let drawn = polyline_lengths(&document).max();
    assert_eq!(
        drawn,
        Some(positive),
        "a point for each row of positive energy"
    );
    // Each plot's legend (the box of 80 % white) is in the corner of its 720 × 440 picture
    // that `legend_corner` gives for its lines, as in the panel.
    let (_, axis) = abscissa_of(history, Abscissa::Time).unwrap();
    for (id, svg) in &plots {
        let kind = PLOT_KINDS.iter().find(|k| k.id == *id).unwrap();
        let lines = kind.lines(history, axis);
        let corner = legend_corner(lines.iter().flat_map(|(_, points)| points.iter().copied()));
        let document = roxmltree::Document::parse(svg).unwrap();
        let legend = document
            .descendants()
            .find(|n| n.has_tag_name("rect") && n.attribute("opacity") == Some("0.8"))
            .expect("a legend box");
        let at = |name: &str| legend.attribute(name).unwrap().parse::<f64>().unwrap();
        let (right, lower) = (at("x") > 360.0, at("y") > 220.0);
        let expected = match corner {
            Corner::UpperRight => (true, false),
            Corner::LowerRight => (true, true),
            Corner::UpperLeft => (false, false),
            Corner::LowerLeft => (false, true),
        };
        assert_eq!(
            (right, lower),
            expected,
            "{id}: the legend is not {corner:?}"
        );
    }
}

/// paper-b-small's unbalanced-force plot after 9000 steps, against time, with the scene's
/// limit set to `limit` (the preset's own when `None`).
fn unbalanced_force_plot(limit: Option<&str>) -> String {
    let assignment = limit.map(|limit| format!("biaxial.unbalanced_force_limit={limit}"));
    let assignments: Vec<&str> = assignment.iter().map(String::as_str).collect();
    let simulation = stepped(paper_b_small_with(&assignments), 9000);
    let plots =
        svg::history_plots(&simulation.history, &simulation.protocol, Abscissa::Time).unwrap();
    plots
        .into_iter()
        .find(|(id, _)| *id == "unbalanced-force")
        .expect("an unbalanced-force plot")
        .1
}

/// The unbalanced-force plot draws the limit that compaction and confinement must get below
/// to end, dashed across the whole plot at the height of its logarithmic axis's mark of that
/// value (within 1 px), and names it with its value in the legend; the limit is the scene's
/// (0.01 in the preset, 0.1 when set so). Drawn at a wrong height (say at the limit itself
/// rather than its log₁₀, or at the other limit) the segments miss the mark by tens of
/// pixels. No other plot of the history has a guide, and a run without a biaxial test has no
/// limit to draw.
#[test]
fn the_unbalanced_force_plot_draws_the_limit_that_ends_the_stages() {
    for (limit, mark) in [(None, "1e-2"), (Some("0.1"), "1e-1")] {
        let svg = unbalanced_force_plot(limit);
        let document = roxmltree::Document::parse(&svg).unwrap();
        let text_of = |n: &roxmltree::Node| n.text().unwrap_or_default().trim().to_owned();
        let value = limit.unwrap_or("0.01");
        let label = format!("limit {value} to end a stage");
        assert!(
            document.descendants().any(|n| text_of(&n) == label),
            "no legend entry {label:?}"
        );
        let mark_y: f64 = document
            .descendants()
            .find(|n| n.has_tag_name("text") && text_of(n) == mark)
            .unwrap_or_else(|| panic!("no axis mark {mark}"))
            .attribute("y")
            .unwrap()
            .parse()
            .unwrap();
        // The guide's dashes: level segments of 6 px drawn at 70 % opacity (its sample in the
        // legend is 18 px long).
        let dashes: Vec<[f64; 3]> = document
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("opacity") == Some("0.7"))
            .filter_map(|n| {
                let xy: Vec<f64> = n
                    .attribute("points")?
                    .split([' ', ','])
                    .filter(|v| !v.is_empty())
                    .map(|v| v.parse().unwrap())
                    .collect();
                let dash = xy.len() == 4 && xy[1] == xy[3] && xy[2] - xy[0] <= 6.0;
                dash.then(|| [xy[0], xy[2], xy[1]])
            })
            .collect();
        assert!(dashes.len() > 20, "{limit:?}: {} dashes", dashes.len());
        for [_, _, y] in &dashes {
            assert!(
                (y - mark_y).abs() <= 1.0,
                "{limit:?}: a dash at y = {y}, the mark at {mark_y}"
            );
        }
        let left = dashes.iter().map(|d| d[0]).fold(f64::INFINITY, f64::min);
        let right = dashes.iter().map(|d| d[1]).fold(0.0, f64::max);
        assert!(
            left < 100.0 && right > 650.0,
            "{limit:?}: from {left} to {right}"
        );
    }
    let simulation = Simulation::new(&scene::load("paper-b-small").unwrap());
    let guides: Vec<&str> = PLOT_KINDS
        .iter()
        .filter(|kind| kind.guide_line(&simulation.protocol).is_some())
        .map(|kind| kind.id)
        .collect();
    assert_eq!(guides, ["unbalanced-force"]);
    let pile = Simulation::new(&scene::load("pile").unwrap());
    assert!(
        PLOT_KINDS
            .iter()
            .all(|kind| kind.guide_line(&pile.protocol).is_none())
    );
}
