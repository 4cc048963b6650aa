//! The timeline's own guards, tested directly: the file format checks the
//! same things first (with messages that name the node and field), so
//! through a file these guards never fire and a broken one would go unseen.
//! And what a pose does when the scene under it changes, and its bounds.

use glam::{Mat4, Vec3};
use inbetween::anim::{
    EditNode, Interpolation, Mesh, Pose, Scene, SceneError, Source, Tangents, Timeline,
    TimelineError, Transform, TreeEdit,
};
use inbetween::common::material::{Material, Shader, Shape};

fn at(x: f32) -> Transform {
    Transform {
        translation: Vec3::new(x, 0.0, 0.0),
        ..Transform::default()
    }
}

/// Two root nodes, keyframes at 0 and 10.
fn two() -> Timeline {
    let mut scene = Scene::new();
    scene.add("a", None, None).unwrap();
    scene.add("b", None, None).unwrap();
    let mut tl = Timeline::new(scene, vec![at(0.0), at(1.0)]).unwrap();
    tl.set_keyframe(10, vec![at(2.0), at(3.0)]).unwrap();
    tl
}

#[test]
fn a_new_timeline_has_the_documented_defaults() {
    let mut scene = Scene::new();
    scene.add("a", None, None).unwrap();
    let tl = Timeline::new(scene, vec![at(0.0)]).unwrap();
    assert_eq!(tl.fps(), 30.0);
    assert_eq!(tl.length(), 1);
    assert_eq!(tl.frames(), &[0]);
    assert_eq!(tl.last_frame(), 0);
    assert_eq!(tl.tangents(), Tangents::Uniform);
}

#[test]
fn fps_must_be_positive_and_finite() {
    let mut tl = two();
    for bad in [0.0, -0.0, -1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let e = tl.set_fps(bad).unwrap_err();
        assert!(
            matches!(e, TimelineError::BadFps(f) if f.to_bits() == bad.to_bits()),
            "{bad}"
        );
        assert_eq!(tl.fps(), 30.0, "unchanged after {bad}");
    }
    assert_eq!(
        tl.set_fps(0.0).unwrap_err().to_string(),
        "fps must be a positive number, not 0"
    );
    tl.set_fps(0.001).unwrap();
    assert_eq!(tl.fps(), 0.001);
    tl.set_fps(240.0).unwrap();
    assert_eq!(tl.fps(), 240.0);
}

#[test]
fn keyframes_must_be_finite_and_cover_every_node() {
    let mut tl = two();
    let before = tl.clone();
    for (bad, field) in [
        (f32::NAN, "translation"),
        (f32::INFINITY, "rotation"),
        (f32::NEG_INFINITY, "scale"),
    ] {
        let mut t = Transform::default();
        match field {
            "translation" => t.translation.y = bad,
            "rotation" => t.rotation_deg.z = bad,
            _ => t.scale.x = bad,
        }
        assert_eq!(
            tl.set_keyframe(5, vec![at(0.0), t]),
            Err(TimelineError::NotFinite(5)),
            "{field}"
        );
        assert_eq!(tl, before, "nothing changes");
    }
    assert_eq!(
        tl.set_keyframe(5, vec![at(0.0), at(f32::NAN)])
            .unwrap_err()
            .to_string(),
        "a transform at frame 5 is not finite"
    );
    assert_eq!(
        tl.set_keyframe(5, vec![at(0.0)]),
        Err(TimelineError::WrongNodeCount { got: 1, want: 2 })
    );
    assert_eq!(
        tl.set_keyframe(5, vec![at(0.0); 3])
            .unwrap_err()
            .to_string(),
        "a keyframe has 3 node transforms but the scene has 2 nodes"
    );
    assert_eq!(tl, before);
    let mut scene = Scene::new();
    scene.add("a", None, None).unwrap();
    assert_eq!(
        Timeline::new(scene.clone(), vec![at(f32::NAN)]),
        Err(TimelineError::NotFinite(0))
    );
    assert_eq!(
        Timeline::new(scene, vec![]),
        Err(TimelineError::WrongNodeCount { got: 0, want: 1 })
    );
}

#[test]
fn keyframes_are_kept_sorted_and_the_length_follows() {
    let mut tl = two();
    tl.set_keyframe(4, vec![at(9.0), at(9.0)]).unwrap();
    tl.set_keyframe(25, vec![at(9.0), at(9.0)]).unwrap();
    assert_eq!(tl.frames(), &[0, 4, 10, 25]);
    assert_eq!(tl.length(), 26);
    assert_eq!(tl.last_frame(), 25);
    tl.set_length(100);
    assert_eq!(tl.length(), 100);
    tl.set_length(3);
    assert_eq!(
        tl.length(),
        25,
        "never below the last keyframe (a loop may close on it)"
    );
    tl.set_length(25);
    assert_eq!(tl.length(), 25);
    tl.set_length(27);
    assert_eq!(tl.length(), 27);
    // Removing the last keyframe leaves the length alone.
    tl.remove_keyframe(25).unwrap();
    assert_eq!((tl.frames(), tl.length()), (&[0, 4, 10][..], 27));
}

#[test]
fn removing_and_moving_keyframes_follow_their_rules() {
    let mut tl = two();
    assert_eq!(tl.remove_keyframe(0), Err(TimelineError::RemoveFrameZero));
    assert_eq!(tl.remove_keyframe(3), Err(TimelineError::NoKeyframe(3)));
    assert_eq!(tl.move_keyframe(0, 5), Err(TimelineError::MoveFrameZero));
    assert_eq!(tl.move_keyframe(3, 5), Err(TimelineError::NoKeyframe(3)));
    assert_eq!(
        tl.move_keyframe(10, 0),
        Err(TimelineError::KeyframeExists(0))
    );
    assert_eq!(
        tl.move_keyframe(10, 0).unwrap_err().to_string(),
        "there is already a keyframe at frame 0"
    );
    tl.move_keyframe(10, 10).unwrap();
    assert_eq!(tl.frames(), &[0, 10]);
    tl.set_keyframe(20, vec![at(5.0), at(5.0)]).unwrap();
    // Past another keyframe: the order is kept, the values go along.
    tl.move_keyframe(10, 30).unwrap();
    assert_eq!(tl.frames(), &[0, 20, 30]);
    assert_eq!(tl.length(), 31);
    assert_eq!(tl.keyframe(30).unwrap().transforms().unwrap()[1], at(3.0));
    assert_eq!(tl.keyframe(20).unwrap().transforms().unwrap()[1], at(5.0));
    tl.move_keyframe(30, 5).unwrap();
    assert_eq!(tl.frames(), &[0, 5, 20]);
    assert_eq!(tl.keyframe(5).unwrap().transforms().unwrap()[0], at(2.0));
    assert!(tl.keyframe(30).is_none());
}

#[test]
fn renaming_keeps_names_unique() {
    let mut tl = two();
    assert_eq!(
        tl.rename(7, "x"),
        Err(TimelineError::Scene(SceneError::NoNode(7)))
    );
    assert_eq!(
        tl.rename(0, "b"),
        Err(TimelineError::Scene(SceneError::DuplicateName("b".into())))
    );
    tl.rename(0, "a").unwrap();
    tl.rename(0, "c").unwrap();
    assert_eq!(tl.scene().index_of("c"), Some(0));
    assert_eq!(tl.scene().index_of("a"), None);
}

#[test]
fn a_hierarchy_edit_that_makes_a_transform_not_finite_is_refused() {
    let mut tl = two();
    let before = tl.clone();
    let edit = TreeEdit::of(tl.scene());
    let e = tl
        .edit_hierarchy(&edit, |key, node, t| {
            if key == 1 && node == 1 {
                at(f32::NAN)
            } else {
                t
            }
        })
        .unwrap_err();
    assert_eq!(e, TimelineError::NotFinite(10));
    assert_eq!(tl, before, "nothing changes");
    // A new node is keyed at frame 0 only; the others keep their keys,
    // with their shapes.
    let eased = inbetween::anim::KeyShape {
        tension: 0.5,
        ..inbetween::anim::KeyShape::DEFAULT
    };
    tl.set_key_shape(10, 1, eased).unwrap();
    let mut edit = TreeEdit::of(tl.scene());
    edit.nodes.push(EditNode {
        name: "c".into(),
        parent: Some(0),
        mesh: None,
        source: Source::New(at(7.0)),
        id: None,
    });
    tl.edit_hierarchy(&edit, |_, _, t| t).unwrap();
    let names: Vec<&str> = tl.scene().nodes().iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["a", "c", "b"]);
    assert_eq!(tl.rest()[1], at(7.0));
    assert_eq!(tl.node_frames(1), &[0]);
    assert_eq!(
        tl.sample(10, Interpolation::Linear)[1].translation,
        at(7.0).translation
    );
    for f in [0, 10] {
        let key = tl.keyframe(f).unwrap();
        assert_eq!(key.transform(2), before.keyframe(f).unwrap().transform(1));
        assert_eq!(key.holds(1), f == 0);
    }
    assert_eq!(tl.keyframe(10).unwrap().shape(2), eased);
}

/// Deleting a node deletes the keyframes that held only it; the others
/// stay, each node's keys with it.
#[test]
fn deleting_the_only_node_a_keyframe_holds_removes_that_keyframe() {
    let mut tl = two();
    tl.key_nodes(20, &[(1, at(4.0))]).unwrap();
    tl.key_nodes(30, &[(0, at(5.0))]).unwrap();
    tl.key_nodes(40, &[(1, at(6.0))]).unwrap();
    assert_eq!(tl.frames(), &[0, 10, 20, 30, 40]);
    let mut edit = TreeEdit::of(tl.scene());
    edit.nodes.remove(1);
    tl.edit_hierarchy(&edit, |_, _, t| t).unwrap();
    assert_eq!(tl.scene().len(), 1);
    assert_eq!(tl.frames(), &[0, 10, 30]);
    assert_eq!(tl.node_frames(0), &[0, 10, 30]);
    assert_eq!(tl.keyframe(30).unwrap().transform(0), Some(&at(5.0)));
}

fn cube() -> Option<Mesh> {
    Some(Mesh {
        shape: Shape::Cube.into(),
        material: Material::new(Shader::Lambert),
    })
}

/// A pose reused across frames notices when the scene under it changed: a
/// mesh swapped, a node added.
#[test]
fn a_pose_follows_changes_of_the_scene() {
    let mut scene = Scene::new();
    scene.add("a", None, cube()).unwrap();
    scene.add("b", Some(0), None).unwrap();
    let mut tl = Timeline::new(scene, vec![at(1.0), at(2.0)]).unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(&tl, 0, Interpolation::Linear);
    assert_eq!(pose.mesh(0).unwrap().shape, Shape::Cube.into());
    assert!(pose.mesh(1).is_none());
    assert_eq!(pose.draws().count(), 1);

    let sphere = Mesh {
        shape: Shape::Sphere.into(),
        material: Material::new(Shader::Fire),
    };
    tl.set_mesh(1, Some(sphere));
    tl.set_mesh(0, None);
    pose.update(&tl, 0, Interpolation::Linear);
    assert!(pose.mesh(0).is_none(), "the removed mesh is gone");
    assert_eq!(pose.mesh(1), Some(&sphere));
    let draws: Vec<usize> = pose.draws().map(|(n, _, _)| n).collect();
    assert_eq!(draws, [1]);

    let mut edit = TreeEdit::of(tl.scene());
    edit.nodes.push(EditNode {
        name: "c".into(),
        parent: None,
        mesh: cube(),
        source: Source::New(at(5.0)),
        id: None,
    });
    tl.edit_hierarchy(&edit, |_, _, t| t).unwrap();
    pose.update(&tl, 0, Interpolation::Linear);
    assert_eq!(pose.len(), 3);
    assert_eq!(pose.subtree_ends(), &[2, 2, 3]);
    assert_eq!(pose.world(2), Mat4::from_translation(Vec3::X * 5.0));
    assert_eq!(pose.world(1), Mat4::from_translation(Vec3::X * 3.0));
}

#[test]
fn mesh_bounds_hold_every_mesh_and_nothing_else() {
    let mut scene = Scene::new();
    scene.add("empty", None, None).unwrap();
    let tl = Timeline::new(scene, vec![at(100.0)]).unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(&tl, 0, Interpolation::Linear);
    assert_eq!(pose.mesh_bounds(), None, "no meshes");

    let mut scene = Scene::new();
    scene.add("far", None, None).unwrap(); // no mesh: not in the bounds
    scene.add("a", None, cube()).unwrap();
    scene.add("b", Some(1), cube()).unwrap();
    let a = Transform {
        translation: Vec3::new(1.0, 2.0, 3.0),
        scale: Vec3::splat(2.0),
        ..Transform::default()
    };
    // b: 45° about z, half size, 4 to the right of a in a's (doubled) space.
    let b = Transform {
        translation: Vec3::new(2.0, 0.0, 0.0),
        rotation_deg: Vec3::new(0.0, 0.0, 45.0),
        scale: Vec3::splat(0.5),
    };
    let tl = Timeline::new(scene, vec![at(-100.0), a, b]).unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(&tl, 0, Interpolation::Linear);
    let (lo, hi) = pose.mesh_bounds().unwrap();
    // a spans (-1, 0, 1)..(3, 4, 5); b is centred at (5, 2, 3), a unit cube
    // turned 45°: √2 either side in x and y, 1 in z.
    let r = 2f32.sqrt();
    let want_lo = Vec3::new(-1.0, 0.0, 1.0);
    let want_hi = Vec3::new(5.0 + r, 4.0, 5.0);
    assert!(lo.abs_diff_eq(want_lo, 1e-5), "{lo} vs {want_lo}");
    assert!(hi.abs_diff_eq(want_hi, 1e-5), "{hi} vs {want_hi}");
}

/// A node drawing one of the scene's own meshes is drawn at its world matrix
/// times the mesh's placement, which puts the normalised mesh back where
/// its vertices were; its bounds are the placed mesh's.
#[test]
fn custom_meshes_are_drawn_where_their_vertices_were() {
    use inbetween::common::geometry::{CustomMesh, Geometry};
    use inbetween::common::material::ShapeRef;
    let mut g = Geometry::default();
    for p in [
        Vec3::new(2.0, 1.0, 0.0),
        Vec3::new(6.0, 1.0, 0.0),
        Vec3::new(2.0, 3.0, 1.0),
    ] {
        g.vertex(p, Vec3::Z);
    }
    g.indices = vec![0, 1, 2];
    let mesh = CustomMesh::normalized("tri", g, true);
    let mut scene = Scene::new();
    let m = scene.add_mesh(mesh.clone());
    let custom = Some(Mesh {
        shape: ShapeRef::Custom(m),
        material: Material::new(Shader::Lambert),
    });
    scene.add("a", None, custom).unwrap();
    let tl = Timeline::new(scene, vec![at(10.0)]).unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(&tl, 0, Interpolation::Linear);
    let (node, model, drawn) = pose.draws().next().unwrap();
    assert_eq!((node, drawn.shape), (0, ShapeRef::Custom(m)));
    assert_eq!(pose.geometry(ShapeRef::Custom(m)), &mesh.geometry);
    assert_eq!(pose.custom_meshes().len(), 1);
    let placed: Vec<Vec3> = mesh
        .geometry
        .vertices
        .iter()
        .map(|v| model.transform_point3(v.position.into()))
        .collect();
    let want = [
        Vec3::new(12.0, 1.0, 0.0),
        Vec3::new(16.0, 1.0, 0.0),
        Vec3::new(12.0, 3.0, 1.0),
    ];
    for (p, w) in placed.iter().zip(want) {
        assert!(p.abs_diff_eq(w, 1e-5), "{p} vs {w}");
    }
    // Bounds of the placed [-1, 1] box: x 12..16, y 0..4 (the longest side
    // sets the scale), z -1.5..2.5, about the centre (14, 2, 0.5).
    let (lo, hi) = pose.mesh_bounds().unwrap();
    assert!(lo.abs_diff_eq(Vec3::new(12.0, 0.0, -1.5), 1e-5), "{lo}");
    assert!(hi.abs_diff_eq(Vec3::new(16.0, 4.0, 2.5), 1e-5), "{hi}");
}

/// T·R·S back from a matrix: what reparenting keeps a world pose with.
#[test]
fn a_transform_comes_back_from_its_matrix() {
    let t = Transform {
        translation: Vec3::new(1.0, -2.0, 3.5),
        rotation_deg: Vec3::new(30.0, -50.0, 120.0),
        scale: Vec3::new(0.5, 2.0, 1.5),
    };
    let back = Transform::from_matrix(t.matrix()).unwrap();
    assert!(
        back.translation.abs_diff_eq(t.translation, 1e-5),
        "{back:?}"
    );
    assert!(back.scale.abs_diff_eq(t.scale, 1e-5), "{back:?}");
    assert!(
        back.rotation_deg.abs_diff_eq(t.rotation_deg, 1e-3),
        "{back:?}"
    );
    assert!(back.matrix().abs_diff_eq(t.matrix(), 1e-5));
    // No T·R·S: a zero scale, or numbers that are not finite.
    let flat = Transform {
        scale: Vec3::new(1.0, 0.0, 1.0),
        ..t
    };
    assert_eq!(Transform::from_matrix(flat.matrix()), None);
    assert_eq!(
        Transform::from_matrix(Mat4::from_translation(Vec3::NAN)),
        None
    );
    assert_eq!(
        Transform::from_matrix(Mat4::IDENTITY),
        Some(Transform::default())
    );
}

/// What the undo history budgets with: a scene's and a keyframe's heap bytes.
#[test]
fn heap_bytes_grow_with_what_is_held() {
    use inbetween::anim::Keyframe;
    let scene = |n: usize, name_len: usize| {
        let mut s = Scene::new();
        for i in 0..n {
            s.add(&format!("{i:0name_len$}"), None, None).unwrap();
        }
        s
    };
    assert!(Scene::new().is_empty());
    assert!(!scene(1, 1).is_empty());
    let (small, big, long_names) = (scene(10, 4), scene(1000, 4), scene(1000, 40));
    assert!(small.heap_bytes() > 10 * std::mem::size_of::<inbetween::anim::Node>());
    assert!(big.heap_bytes() > 50 * small.heap_bytes());
    assert!(long_names.heap_bytes() >= big.heap_bytes() + 2 * 1000 * 36);
    // A keyframe: each transform (36 bytes) and its interpolation values (48).
    let k = Keyframe::new(vec![Transform::default(); 10]);
    assert_eq!(k.heap_bytes(), 10 * (36 + 48));
    assert_eq!(Keyframe::new(vec![]).heap_bytes(), 0);
}

#[test]
fn the_scenes_own_meshes_have_indices_and_names() {
    use inbetween::common::geometry::{CustomMesh, Geometry};
    use inbetween::common::material::ShapeRef;
    let mut scene = Scene::new();
    let revision = scene.revision();
    let a = scene.add_mesh(CustomMesh::normalized("rock", Geometry::default(), false));
    assert_ne!(scene.revision(), revision, "a new mesh is a change");
    let b = scene.add_mesh(CustomMesh::normalized("tree", Geometry::default(), true));
    assert_eq!((a, b), (0, 1));
    assert_eq!(scene.meshes().len(), 2);
    assert_eq!(scene.shape_name(ShapeRef::Custom(1)), "tree");
    assert_eq!(scene.shape_name(ShapeRef::Custom(0)), "rock");
    assert_eq!(scene.shape_name(ShapeRef::Custom(2)), "(missing mesh)");
    assert_eq!(scene.shape_name(Shape::Torus.into()), "torus");
    // A node may draw only a mesh the scene has.
    let draws = |m| {
        Some(Mesh {
            shape: ShapeRef::Custom(m),
            material: Material::new(Shader::Lambert),
        })
    };
    assert_eq!(scene.add("ok", None, draws(1)), Ok(0));
    // A rebuilt tree keeps the scene's meshes, and its nodes still draw them.
    let (rebuilt, _) = TreeEdit::of(&scene).build().unwrap();
    assert_eq!(rebuilt.meshes().len(), 2);
    assert_eq!(rebuilt.shape_name(ShapeRef::Custom(1)), "tree");
    assert_eq!(
        scene.add("bad", None, draws(2)),
        Err(SceneError::NoMesh {
            node: "bad".into(),
            mesh: 2,
            count: 2
        })
    );
}

/// Moving an entry of a tree edit to the end of the list: the entries
/// after it move up one, and every parent reference follows.
#[test]
fn move_last_keeps_parent_references() {
    let mut scene = Scene::new();
    let a = scene.add("a", None, None).unwrap();
    let b = scene.add("b", Some(a), None).unwrap();
    scene.add("c", Some(b), None).unwrap();
    scene.add("d", None, None).unwrap();
    let mut edit = TreeEdit::of(&scene);
    edit.move_last(1); // b
    let names: Vec<&str> = edit.nodes.iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["a", "c", "d", "b"]);
    let parents: Vec<Option<usize>> = edit.nodes.iter().map(|n| n.parent).collect();
    assert_eq!(parents, [None, Some(3), None, Some(0)]);
    let (built, sources) = edit.build().unwrap();
    let names: Vec<&str> = built.nodes().iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, ["a", "b", "c", "d"], "depth-first again");
    assert_eq!(sources, [0, 1, 2, 3].map(Source::Old));
    // Moving the first entry: references to entries after it move up one.
    let mut edit = TreeEdit::of(&scene);
    edit.move_last(0); // a
    let parents: Vec<Option<usize>> = edit.nodes.iter().map(|n| n.parent).collect();
    assert_eq!(parents, [Some(3), Some(0), None, None]);
    // Moving the last entry changes nothing.
    let mut edit = TreeEdit::of(&scene);
    edit.move_last(3);
    let parents: Vec<Option<usize>> = edit.nodes.iter().map(|n| n.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(1), None]);
}
