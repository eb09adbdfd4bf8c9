//! The draw list: colour by bond state, bond and break marks, force chains, walls, picking.

use crumble::draw::{
    BREAK_FADE_STEPS, DrawList, Extent, Layers, SegmentKind, colour, convex_polygon_contains,
    force_chain_width, legend,
};
use crumble::scene;
use crumble::sim::{WallSpan, World, WorldParams};
use crumble::simulation::Simulation;
use glam::DVec2;

/// The crush-single preset stepped until its particle has split into at least two fragments.
fn crushed() -> Simulation {
    let scene = scene::load("crush-single").unwrap();
    let mut simulation = Simulation::new(&scene);
    while simulation.world.clusters().count() < 2 {
        simulation.advance().unwrap();
        assert!(!simulation.finished(), "crush-single ended before it broke");
    }
    simulation
}

fn segments_of(list: &DrawList, kind: SegmentKind) -> usize {
    list.segments.iter().filter(|s| s.kind == kind).count()
}

#[test]
fn draw_an_intact_particle_in_its_base_colour_with_green_bonds() {
    let scene = scene::load("crush-single").unwrap();
    let list = DrawList::of_world(&scene.world, &Layers::default(), None);
    let base = scene.world.bodies()[0].base;
    assert_eq!(list.polygons.len(), scene.world.bodies().len());
    assert!(
        list.polygons
            .iter()
            .all(|p| p.fill == colour::base_colour(base))
    );
    let bonds = scene.world.bonds().len();
    assert!(bonds > 0);
    assert_eq!(segments_of(&list, SegmentKind::Bond), bonds);
    // Unloaded bonds: utilisation 0, the green end of the ramp.
    for s in list.segments.iter().filter(|s| s.kind == SegmentKind::Bond) {
        assert_eq!(s.stroke.colour, colour::utilisation_colour(0.0));
    }
    assert!(list.markers.is_empty());
}

#[test]
fn draw_a_crushed_particle_in_fragment_colours_with_break_marks() {
    let simulation = crushed();
    let world = &simulation.world;
    let clusters = world.clusters();
    let list = DrawList::of_world(world, &Layers::default(), None);
    let base = world.bodies()[0].base;
    for polygon in &list.polygons {
        assert_ne!(
            polygon.fill,
            colour::base_colour(base),
            "body {}",
            polygon.body
        );
    }
    // Bodies share a fill exactly when they share a fragment.
    for a in &list.polygons {
        for b in &list.polygons {
            assert_eq!(
                a.fill == b.fill,
                clusters.label(a.body) == clusters.label(b.body),
                "bodies {} and {}",
                a.body,
                b.body
            );
        }
    }
    let broken = world.bonds().iter().filter(|b| !b.is_intact()).count();
    let intact = world.bonds().len() - broken;
    assert_eq!(segments_of(&list, SegmentKind::Bond), intact);
    assert_eq!(list.markers.len(), broken);
    for event in world.breaks() {
        assert!(
            list.segments
                .iter()
                .any(|s| s.kind == SegmentKind::BrokenBond(event.mode)
                    && s.stroke.colour.r == colour::break_colour(event.mode).r)
        );
    }
}

#[test]
fn draw_break_marks_fade_and_vanish_after_the_fade_time() {
    let mut world = crushed().world;
    let opacity = |world: &World| {
        DrawList::of_world(world, &Layers::default(), None)
            .markers
            .iter()
            .map(|m| m.colour.a)
            .max()
    };
    let last_break = |world: &World| world.breaks().last().unwrap().step;
    let step_to = |world: &mut World, step: u64| {
        while world.step_count() < step {
            world.step().unwrap();
        }
    };
    let newest = *world.breaks().last().unwrap();
    // Its mark is drawn from the step after it broke, nearly opaque...
    assert!(opacity(&world).unwrap() > 250);
    // ... and half-way through the fade at half opacity.
    step_to(&mut world, newest.step + BREAK_FADE_STEPS / 2);
    let half = colour::break_colour(newest.mode).with_opacity(0.5);
    assert!(
        DrawList::of_world(&world, &Layers::default(), None)
            .markers
            .iter()
            .any(|m| m.colour == half),
        "no half-faded {:?} mark",
        newest.mode
    );
    // Further breaks would restart the clock: wait until the newest mark has faded.
    while world.step_count() <= last_break(&world) + BREAK_FADE_STEPS {
        let target = last_break(&world) + BREAK_FADE_STEPS + 1;
        step_to(&mut world, target);
    }
    assert_eq!(opacity(&world), None);
}

#[test]
fn draw_a_rigid_scene_without_bond_marks() {
    let scene = scene::load("pile").unwrap();
    assert!(scene.world.bonds().is_empty());
    let list = DrawList::of_world(&scene.world, &Layers::ALL, None);
    assert_eq!(segments_of(&list, SegmentKind::Bond), 0);
    assert!(list.markers.is_empty());
    let fills: std::collections::HashSet<_> = list.polygons.iter().map(|p| p.fill).collect();
    assert!(fills.len() > 5, "bases get several calm colours: {fills:?}");
}

#[test]
fn draw_force_chains_wider_for_larger_normal_forces() {
    let mut simulation = Simulation::new(&scene::load("pile").unwrap());
    for _ in 0..3000 {
        simulation.advance().unwrap();
    }
    let world = &simulation.world;
    assert!(world.contacts().len() > 10);
    let list = DrawList::of_world(world, &Layers::ALL, None);
    let mut chains: Vec<(f64, f32)> = world
        .contacts()
        .iter()
        .chain(world.wall_contacts())
        .filter(|c| c.normal_force > 0.0)
        .map(|c| c.normal_force)
        .zip(
            list.segments
                .iter()
                .filter(|s| s.kind == SegmentKind::ForceChain)
                .map(|s| s.stroke.width_px),
        )
        .collect();
    assert_eq!(
        chains.len(),
        segments_of(&list, SegmentKind::ForceChain),
        "one link per loaded contact"
    );
    chains.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(chains.windows(2).all(|w| w[0].1 <= w[1].1));
    assert!(chains.first().unwrap().1 < chains.last().unwrap().1);
    assert_eq!(
        chains.last().unwrap().1,
        crumble::draw::FORCE_CHAIN_MAX_WIDTH_PX
    );
    assert!(force_chain_width(1.0, 4.0) < force_chain_width(2.0, 4.0));
    assert_eq!(
        list.arrows.len(),
        world.contacts().len() + world.wall_contacts().len()
    );
    assert_eq!(list.labels.len(), world.bodies().len());
}

/// The walls of a biaxial box are drawn over their loaded spans: each lateral wall between the
/// platens and each platen between the lateral walls, so that the four lines meet at the box's
/// corners (1e-9 m) instead of running across the whole picture; the fit box holds them and
/// every body.
#[test]
fn draw_walls_over_their_spans_and_fit_them() {
    let scene = scene::load("paper-b-small").unwrap();
    let list = DrawList::of_world(&scene.world, &Layers::default(), None);
    let extent = list.extent.unwrap();
    let walls: Vec<_> = list
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Wall)
        .collect();
    let world_walls = scene.world.walls();
    assert_eq!(walls.len(), world_walls.len());
    let on_face =
        |p: DVec2, wall: &crumble::sim::Wall| (p - wall.point).dot(wall.normal).abs() < 1e-9;
    for (segment, wall) in walls.iter().zip(world_walls) {
        assert!(
            on_face(segment.a, wall) && on_face(segment.b, wall),
            "{}",
            wall.name
        );
        let WallSpan::BetweenWalls(a, b) = wall.span else {
            panic!("{} of a biaxial box spans two walls", wall.name);
        };
        assert!(
            on_face(segment.a, &world_walls[a]),
            "{} starts at {}",
            wall.name,
            world_walls[a].name
        );
        assert!(
            on_face(segment.b, &world_walls[b]),
            "{} ends at {}",
            wall.name,
            world_walls[b].name
        );
        for end in [segment.a, segment.b] {
            assert!(end.cmpge(extent.min).all() && end.cmple(extent.max).all());
            let corners = walls
                .iter()
                .filter(|other| other.a.distance(end) < 1e-9 || other.b.distance(end) < 1e-9)
                .count();
            assert_eq!(
                corners, 2,
                "{}: a corner is where two walls meet",
                wall.name
            );
        }
    }
    for polygon in &list.polygons {
        for v in &polygon.vertices {
            assert!(v.cmpge(extent.min).all() && v.cmple(extent.max).all());
        }
    }
}

/// A wall with a fixed loaded length (the pile's floor, 0.8 m) is drawn that long, across from
/// the middle of the box around the bodies and the walls' points; one without a span (the
/// pile's sides) is drawn across that box, not to the edge of the picture.
#[test]
fn draw_a_fixed_span_wall_at_its_length_across_from_the_bodies() {
    let scene = scene::load("pile").unwrap();
    let world = &scene.world;
    let list = DrawList::of_world(world, &Layers::default(), None);
    let vertices = list
        .polygons
        .iter()
        .flat_map(|p| p.vertices.iter().copied());
    let around = Extent::around(vertices.chain(world.walls().iter().map(|w| w.point))).unwrap();
    let drawn: Vec<_> = list
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Wall)
        .collect();
    assert_eq!(drawn.len(), 3);
    let floor = &world.walls()[0];
    assert_eq!(floor.span, WallSpan::Fixed(0.8));
    assert!((drawn[0].a.distance(drawn[0].b) - 0.8).abs() < 1e-12);
    let middle = 0.5 * (drawn[0].a + drawn[0].b);
    assert!(
        (middle.x - around.centre().x).abs() < 1e-12,
        "across from the middle"
    );
    assert!(
        (middle - floor.point).dot(floor.normal).abs() < 1e-12,
        "on the face"
    );
    for side in &drawn[1..] {
        assert!((side.a.distance(side.b) - around.size().y).abs() < 1e-9);
    }
}

#[test]
fn draw_picks_the_body_under_a_point_and_outlines_its_cluster() {
    let scene = scene::load("crush-single").unwrap();
    let world = &scene.world;
    let list = DrawList::of_world(world, &Layers::default(), Some(1));
    for (k, body) in world.bodies().iter().enumerate() {
        assert_eq!(list.body_at(body.position), Some(k));
    }
    let far = list.extent.unwrap().max + DVec2::splat(1.0);
    assert_eq!(list.body_at(far), None);
    // One intact particle: the selected body and all the others of its cluster.
    assert_eq!(list.highlights.len(), world.bodies().len());
    assert_eq!(list.highlights.last().unwrap().body, 1);
    assert_eq!(
        list.highlights.last().unwrap().outline.colour,
        colour::SELECTED
    );
    let out_of_range = DrawList::of_world(world, &Layers::default(), Some(99));
    assert!(out_of_range.highlights.is_empty());
}

#[test]
fn draw_an_empty_world_without_panicking() {
    let world = World::new(WorldParams {
        thickness: 1.0,
        gravity: DVec2::ZERO,
        contact: scene::load("pile").unwrap().world.params().contact,
        damping: Default::default(),
        dt: 1e-4,
    });
    let list = DrawList::of_world(&world, &Layers::ALL, Some(0));
    assert!(list.polygons.is_empty() && list.segments.is_empty());
    assert_eq!(list.extent, None);
    assert_eq!(list.body_at(DVec2::ZERO), None);
    assert!(!convex_polygon_contains(&[], DVec2::ZERO));
}

#[test]
fn draw_legend_lists_only_the_layers_that_are_on() {
    let all = legend(&Layers::ALL);
    let none = legend(&Layers {
        bond_utilisation: false,
        force_chains: false,
        contact_normals: false,
        particle_ids: false,
    });
    assert!(all.len() > none.len());
    assert!(all.iter().any(|e| e.text.contains("shear")));
    assert!(!none.iter().any(|e| e.text.contains("bond")));
}
