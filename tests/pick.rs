//! Picking against the shapes' real triangles: the centre of every shape
//! under two cameras, a node hidden behind another, empty space.

use glam::{Vec2, Vec3};
use inbetween::anim::{Mesh, Pose, Scene, Timeline, Transform};
use inbetween::common::material::{Material, Shader, Shape};
use inbetween::view::pick::{Ray, pick};
use inbetween::view::stage::Camera;

const ASPECT: f32 = 16.0 / 9.0;

fn cameras() -> [Camera; 2] {
    [
        Camera {
            eye: Vec3::new(0.0, 0.0, 6.0),
            target: Vec3::ZERO,
            fov_y_deg: 40.0,
        },
        Camera {
            eye: Vec3::new(4.0, -1.0, 3.0),
            target: Vec3::new(0.5, 0.2, -0.3),
            fov_y_deg: 55.0,
        },
    ]
}

fn mesh(shape: Shape) -> Option<Mesh> {
    Some(Mesh {
        shape: shape.into(),
        material: Material::new(Shader::Lambert),
    })
}

/// A pose of nodes, each a shape with a transform.
fn pose(nodes: &[(Shape, Transform)]) -> Pose {
    let mut scene = Scene::new();
    for (i, (shape, _)) in nodes.iter().enumerate() {
        scene.add(&format!("n{i}"), None, mesh(*shape)).unwrap();
    }
    let tl = Timeline::new(scene, nodes.iter().map(|(_, t)| *t).collect()).unwrap();
    let mut pose = Pose::new(tl.scene());
    pose.update(&tl, 0, Default::default());
    pose
}

/// The ray through the pixel where `p` is seen.
fn ray_at(camera: &Camera, p: Vec3) -> Ray {
    let ndc = (camera.proj(ASPECT) * camera.view()).project_point3(p);
    Ray::through(camera, ASPECT, Vec2::new(ndc.x, ndc.y))
}

#[test]
fn the_centre_of_every_shape_picks_it_under_two_cameras() {
    let place = Transform {
        translation: Vec3::new(0.3, 0.1, -0.2),
        rotation_deg: Vec3::new(20.0, 30.0, 0.0),
        scale: Vec3::new(1.0, 0.8, 1.2),
    };
    for camera in cameras() {
        for shape in Shape::ALL {
            // the shape, and a decoy off to the side
            let decoy = Transform {
                translation: Vec3::new(-6.0, 0.0, 0.0),
                ..Transform::default()
            };
            let p = pose(&[(Shape::Cube, decoy), (shape, place)]);
            let hit = pick(&p, &ray_at(&camera, place.translation));
            assert_eq!(
                hit.map(|h| h.node),
                Some(1),
                "{shape:?} from {:?}",
                camera.eye
            );
            // the hit is on the near side of the shape, in front of its centre
            let h = hit.unwrap();
            assert!(h.distance < (camera.eye - place.translation).length());
        }
    }
}

#[test]
fn a_node_behind_another_is_not_picked_and_empty_space_picks_nothing() {
    for camera in cameras() {
        let forward = (camera.target - camera.eye).normalize();
        let front = camera.eye + forward * 3.0;
        let back = camera.eye + forward * 6.0;
        let at = |p: Vec3, s: f32| Transform {
            translation: p,
            scale: Vec3::splat(s),
            ..Transform::default()
        };
        // the big one behind covers the small one's silhouette and more
        let p = pose(&[
            (Shape::Sphere, at(back, 1.5)),
            (Shape::Sphere, at(front, 0.3)),
        ]);
        assert_eq!(pick(&p, &ray_at(&camera, front)).map(|h| h.node), Some(1));
        // just outside the small sphere, the big one behind it
        let beside = front + camera.view().inverse().transform_vector3(Vec3::X) * 0.45;
        assert_eq!(pick(&p, &ray_at(&camera, beside)).map(|h| h.node), Some(0));
        // far to the side: nothing
        let away = front + camera.view().inverse().transform_vector3(Vec3::X) * 3.0;
        assert_eq!(pick(&p, &ray_at(&camera, away)), None);
    }
}

#[test]
fn the_hole_of_a_torus_and_the_corner_of_a_box_are_empty() {
    // Not bounding boxes: a ray down the torus' axis passes through its hole,
    // and one through the corner of the sphere's box misses the sphere.
    let down = Camera {
        eye: Vec3::new(0.0, 6.0, 0.001),
        target: Vec3::ZERO,
        fov_y_deg: 40.0,
    };
    let p = pose(&[(Shape::Torus, Transform::default())]);
    assert_eq!(pick(&p, &ray_at(&down, Vec3::ZERO)), None);
    assert!(pick(&p, &ray_at(&down, Vec3::new(0.7, 0.0, 0.0))).is_some());
    let front = cameras()[0];
    let p = pose(&[(Shape::Sphere, Transform::default())]);
    assert_eq!(pick(&p, &ray_at(&front, Vec3::new(0.9, 0.9, 1.0))), None);
    let p = pose(&[(Shape::Cube, Transform::default())]);
    assert!(pick(&p, &ray_at(&front, Vec3::new(0.9, 0.9, 1.0))).is_some());
}

#[test]
fn of_two_nodes_in_one_place_the_first_in_the_tree_is_picked() {
    // The same shape at the same place is hit at the same distance through
    // both: a tie goes to the node met first (nearest box, then tree order),
    // never to the later one, however the nodes are ordered.
    let place = Transform {
        translation: Vec3::new(0.2, -0.1, 0.0),
        ..Transform::default()
    };
    for camera in cameras() {
        for shape in [Shape::Cube, Shape::Sphere] {
            let p = pose(&[(shape, place), (shape, place), (Shape::Cone, place)]);
            let hit = pick(&p, &ray_at(&camera, place.translation)).unwrap();
            assert_eq!(hit.node, 0, "{shape:?} from {:?}", camera.eye);
        }
    }
}
