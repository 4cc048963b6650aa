//! The keyframe file: round trips, every bad-file case with its own message,
//! atomic saves.

mod support;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use glam::Vec3;
use inbetween::anim::Document;
use inbetween::anim::{Interpolation, Scene, Tangents, Timeline, Transform};
use inbetween::common::material::{Material, ParamError, ParamValueError, Shader, Shape};
use inbetween::formats::keyframe;
use proptest::prelude::*;

fn scratch(name: &str) -> PathBuf {
    support::scratch("file_format", name)
}

const GOOD: &str = r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 24,
  "nodes": [
    { "name": "base", "mesh": { "shape": "cube" }, "children": [
      { "name": "arm", "mesh": { "shape": "sphere", "shader": "fire", "params": { "speed": 2, "color1": [1, 0, 0] } } }
    ] }
  ],
  "keyframes": [
    { "frame": 0, "nodes": { "base": {}, "arm": { "translation": [0, 1, 0] } } },
    { "frame": 12, "nodes": { "base": { "rotation_deg": [0, 90, 0] }, "arm": { "scale": [2, 2, 2] } } }
  ]
}"#;

fn parse(text: &str) -> Result<Document, String> {
    keyframe::parse(text, Path::new("test.json")).map_err(|e| e.to_string())
}

/// GOOD with one substring replaced.
fn with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

#[test]
fn a_good_file_loads_with_defaults_filled_in() {
    let a = parse(GOOD).unwrap();
    let tl = &a.timeline;
    assert_eq!(tl.fps(), 24.0);
    assert_eq!(tl.frames(), &[0, 12]);
    assert_eq!(tl.length(), 13);
    let arm = &tl.scene().nodes()[1];
    assert_eq!(arm.parent, Some(0));
    let m = arm.mesh.unwrap().material;
    assert_eq!(m.shader, Shader::Fire);
    assert_eq!(m.get("speed"), Some(&[2.0][..]));
    assert_eq!(
        m.get("turbulence"),
        Material::new(Shader::Fire).get("turbulence")
    );
    let k0 = tl.keyframe(0).unwrap().transforms().unwrap();
    assert_eq!(k0[0], Transform::default());
    assert_eq!(k0[1].translation, Vec3::Y);
}

fn assert_err(text: &str, want: &[&str]) {
    let e = parse(text).expect_err("should fail");
    assert!(e.starts_with("test.json"), "names the file: {e}");
    for w in want {
        assert!(e.contains(w), "`{e}` should contain `{w}`");
    }
}

/// Parses `text` and returns the problem and the whole message.
fn problem(text: &str) -> (keyframe::Problem, String) {
    let e = keyframe::parse(text, Path::new("test.json")).expect_err("should fail");
    let message = e.to_string();
    (e.problem, message)
}

/// A text with one fault, what the problem must be, and its whole message
/// (after "test.json: ").
type ProblemCase = (String, fn(&keyframe::Problem) -> bool, &'static str);

/// Every check of the loader has its own variant and its whole message: a
/// test that matched only a word any failure contains would pass on any of them.
#[test]
fn each_problem_has_its_own_variant_and_message() {
    let cases = [
        keyframe_problems(),
        scene_and_number_problems(),
        parameter_problems(),
        header_and_stage_problems(),
    ];
    let mut checked = 0;
    for (text, is, message) in cases.into_iter().flatten() {
        let (p, got) = problem(&text);
        assert!(is(&p), "{message}: got {p:?}");
        assert_eq!(got, format!("test.json: {message}"));
        checked += 1;
    }
    assert_eq!(checked, 34, "every case is checked");
}

/// Faults of the keyframes: their frames, and the nodes they key.
fn keyframe_problems() -> Vec<ProblemCase> {
    use keyframe::Problem as P;
    vec![
        (
            with("\"frame\": 12", "\"frame\": 0"),
            |p| matches!(p, P::TwoKeyframes(0)),
            "two keyframes at frame 0",
        ),
        (
            with("\"frame\": 12", "\"frame\": -12"),
            |p| matches!(p, P::NegativeFrame(-12)),
            "keyframe frame -12 is negative",
        ),
        (
            with("\"frame\": 12", "\"frame\": 100000001"),
            |p| matches!(p, P::FrameTooLate(100_000_001)),
            "keyframe frame 100000001 is beyond the last allowed frame 100000000",
        ),
        (
            with("\"frame\": 0", "\"frame\": 3"),
            |p| matches!(p, P::NoFrameZero),
            "no keyframe at frame 0 (every animation starts with one)",
        ),
        (
            with("\"arm\": { \"translation\"", "\"elbow\": { \"translation\""),
            |p| matches!(p, P::UnknownNode { frame: 0, node } if node == "elbow"),
            "keyframe at frame 0: unknown node `elbow`",
        ),
        (
            with("\"base\": {}, ", ""),
            |p| matches!(p, P::MissingNode { frame: 0, node } if node == "base"),
            "keyframe at frame 0 has no transform for node `base` (frame 0 holds every node)",
        ),
        (
            with("\"base\": { \"rotation_deg\": [0, 90, 0] }, ", ""),
            |p| matches!(p, P::MissingNode { frame: 12, node } if node == "base"),
            "keyframe at frame 12 has no transform for node `base` (keys for some of the nodes need version 4)",
        ),
        (
            with("\"version\": 1", "\"version\": 4").replacen("\"base\": {}, ", "", 1),
            |p| matches!(p, P::MissingNode { frame: 0, node } if node == "base"),
            "keyframe at frame 0 has no transform for node `base` (frame 0 holds every node)",
        ),
        (
            with("\"version\": 1", "\"version\": 4").replacen(
                "\"base\": { \"rotation_deg\": [0, 90, 0] }, \"arm\": { \"scale\": [2, 2, 2] }",
                "",
                1,
            ),
            |p| matches!(p, P::EmptyKeyframe(12)),
            "keyframe at frame 12 keys no node",
        ),
        (
            with("\"base\": {}, ", "\"arm\": {}, "),
            |p| matches!(p, P::NodeTwice { frame: 0, node } if node == "arm"),
            "keyframe at frame 0 lists node `arm` twice",
        ),
    ]
}

/// Faults of the scene's names, the timing, and numbers that are not finite.
fn scene_and_number_problems() -> Vec<ProblemCase> {
    use inbetween::anim::{SceneError, TimelineError};
    use keyframe::Problem as P;
    vec![
        (
            with("\"name\": \"arm\"", "\"name\": \"base\""),
            |p| matches!(p, P::Scene(SceneError::DuplicateName(n)) if n == "base"),
            "node name `base` is used twice",
        ),
        (
            with("\"name\": \"arm\"", "\"name\": \"\""),
            |p| matches!(p, P::Scene(SceneError::EmptyName)),
            "a node has an empty name",
        ),
        (
            with("\"fps\": 24", "\"fps\": 0"),
            |p| matches!(p, P::Timeline(TimelineError::BadFps(f)) if *f == 0.0),
            "fps must be a positive number, not 0",
        ),
        (
            with("\"fps\": 24", "\"fps\": -3"),
            |p| matches!(p, P::Timeline(TimelineError::BadFps(f)) if *f == -3.0),
            "fps must be a positive number, not -3",
        ),
        (
            with("\"fps\": 24,", "\"fps\": 24, \"length\": 11,"),
            |p| {
                matches!(
                    p,
                    P::LengthTooShort {
                        length: 11,
                        last: 12
                    }
                )
            },
            "length 11 ends before the keyframe at frame 12",
        ),
        (
            with("[0, 1, 0]", "[0, 1e39, 0]"),
            |p| matches!(p, P::NotFinite { what, .. } if what == "keyframe at frame 0, node `arm`, translation"),
            "keyframe at frame 0, node `arm`, translation: [0, inf, 0] is not a finite number",
        ),
        (
            with(
                "\"rotation_deg\": [0, 90, 0]",
                "\"rotation_deg\": [0, -1e39, 0]",
            ),
            |p| matches!(p, P::NotFinite { what, .. } if what == "keyframe at frame 12, node `base`, rotation_deg"),
            "keyframe at frame 12, node `base`, rotation_deg: [0, -inf, 0] is not a finite number",
        ),
        (
            with("\"scale\": [2, 2, 2]", "\"scale\": [2, 2, 1e39]"),
            |p| matches!(p, P::NotFinite { what, .. } if what == "keyframe at frame 12, node `arm`, scale"),
            "keyframe at frame 12, node `arm`, scale: [2, 2, inf] is not a finite number",
        ),
    ]
}

/// Faults of a mesh's shader parameters.
fn parameter_problems() -> Vec<ProblemCase> {
    use keyframe::Problem as P;
    vec![
        (
            with("\"speed\": 2", "\"sped\": 2"),
            |p| matches!(p, P::Param { node, source: ParamValueError::Param(ParamError::Unknown { .. }) } if node == "arm"),
            "node `arm`: shader `fire` has no parameter `sped` (it has: color1, speed, color2, \
             scale, turbulence, crease, intensity, world_up, seed)",
        ),
        (
            with("\"speed\": 2", "\"speed\": [2, 2]"),
            |p| {
                matches!(
                    p,
                    P::Param {
                        source: ParamValueError::Param(ParamError::WrongLength { .. }),
                        ..
                    }
                )
            },
            "node `arm`: parameter `speed` is a single number",
        ),
        (
            with("\"speed\": 2", "\"speed\": 400"),
            |p| {
                matches!(
                    p,
                    P::Param {
                        source: ParamValueError::Param(ParamError::OutOfRange { .. }),
                        ..
                    }
                )
            },
            "node `arm`: parameter `speed` = 400 is outside [0, 4]",
        ),
        (
            with("\"speed\": 2", "\"speed\": \"fast\""),
            |p| matches!(p, P::Param { node, source: ParamValueError::NotNumber { param, .. } } if node == "arm" && param == "speed"),
            "node `arm`: parameter `speed` must be a number or [r, g, b], not \"fast\"",
        ),
        (
            with("\"color1\": [1, 0, 0]", "\"color1\": [1, \"red\", 0]"),
            |p| matches!(p, P::Param { node, source: ParamValueError::NotNumbers { param } } if node == "arm" && param == "color1"),
            "node `arm`: parameter `color1` must hold numbers",
        ),
    ]
}

/// Faults of the top of the file: what it is, its version, its nodes, the camera and the light.
fn header_and_stage_problems() -> Vec<ProblemCase> {
    use keyframe::Problem as P;
    let camera = |c: &str| with("\"fps\": 24,", &format!("\"fps\": 24, \"camera\": {c},"));
    vec![
        (
            with("inbetween-keyframes", "blender"),
            |p| matches!(p, P::WrongFormat(_)),
            "not an inbetween keyframe file: \"format\" is \"blender\", expected \"inbetween-keyframes\"",
        ),
        (
            with("\"format\": \"inbetween-keyframes\",", ""),
            |p| matches!(p, P::NoFormat),
            "not an inbetween keyframe file: no \"format\": \"inbetween-keyframes\" at the top",
        ),
        (
            with("\"version\": 1", "\"version\": 7"),
            |p| matches!(p, P::UnsupportedVersion(_)),
            "file version 7 is not supported; this build reads versions 1 to 6",
        ),
        (
            with("\"version\": 1,", ""),
            |p| matches!(p, P::NoVersion),
            "no \"version\" at the top",
        ),
        (
            r#"{ "format": "inbetween-keyframes", "version": 1, "nodes": [], "keyframes": [] }"#
                .to_string(),
            |p| matches!(p, P::NoNodes),
            "the scene has no nodes",
        ),
        (
            camera(r#"{ "eye": [1, 2, 3], "target": [1, 2, 3] }"#),
            |p| matches!(p, P::CameraEyeIsTarget),
            "camera eye and target are the same point",
        ),
        (
            camera(r#"{ "eye": [1, 2, 3], "target": [0, 0, 0], "fov_deg": 170 }"#),
            |p| matches!(p, P::BadFov(f) if *f == 170.0),
            "camera fov_deg 170 is outside (1, 170)",
        ),
        (
            camera(r#"{ "eye": [1, 2, 3], "target": [0, 0, 0], "fov_deg": 1 }"#),
            |p| matches!(p, P::BadFov(f) if *f == 1.0),
            "camera fov_deg 1 is outside (1, 170)",
        ),
        (
            camera(r#"{ "eye": [1, 2, 1e39], "target": [0, 0, 0] }"#),
            |p| matches!(p, P::NotFinite { what, .. } if what == "camera eye"),
            "camera eye: [1, 2, inf] is not a finite number",
        ),
        (
            camera(r#"{ "eye": [1, 2, 3], "target": [1e39, 0, 0] }"#),
            |p| matches!(p, P::NotFinite { what, .. } if what == "camera target"),
            "camera target: [inf, 0, 0] is not a finite number",
        ),
        (
            with(
                "\"fps\": 24,",
                "\"fps\": 24, \"light\": { \"position\": [0, 1e39, 0] },",
            ),
            |p| matches!(p, P::NotFinite { what, .. } if what == "light position"),
            "light position: [0, inf, 0] is not a finite number",
        ),
    ]
}

#[test]
fn camera_fov_inside_the_range_loads_and_defaults_to_40() {
    let camera = |c: &str| with("\"fps\": 24,", &format!("\"fps\": 24, \"camera\": {c},"));
    for fov in [1.01f32, 40.0, 169.9] {
        let d = parse(&camera(&format!(
            r#"{{ "eye": [1, 2, 3], "target": [0, 0, 0], "fov_deg": {fov} }}"#
        )))
        .unwrap();
        assert_eq!(d.camera.unwrap().fov_deg, fov);
    }
    let d = parse(&camera(r#"{ "eye": [1, 2, 3], "target": [0, 0, 0] }"#)).unwrap();
    let c = d.camera.unwrap();
    assert_eq!(
        (c.eye, c.target, c.fov_deg),
        ([1.0, 2.0, 3.0], [0.0; 3], 40.0)
    );
}

#[test]
fn malformed_json_names_line_and_column() {
    assert_err(
        &with("\"fps\": 24,", "\"fps\": 24,,"),
        &["test.json:4:13", "key must be a string"],
    );
    assert_eq!(
        parse("{").unwrap_err(),
        "test.json:1:1: EOF while parsing an object"
    );
    for empty in ["", " \n\t"] {
        assert_eq!(
            parse(empty).unwrap_err(),
            format!("test.json: the file is empty; expected {WHAT_A_FILE_IS}")
        );
    }
    assert_eq!(
        parse(&with("[0, 1, 0]", "[0, NaN, 0]")).unwrap_err(),
        "test.json:11:70: expected value"
    );
}

const WHAT_A_FILE_IS: &str = "a keyframe file: a JSON object { \"format\": \"inbetween-keyframes\", \
                              \"version\": 1, \"nodes\": [...], \"keyframes\": [...] }";

#[test]
fn a_file_that_is_not_an_object_says_what_a_keyframe_file_is() {
    for (text, found) in [
        ("42", "integer `42`"),
        ("null", "null"),
        ("[]", "sequence"),
        ("[\"inbetween-keyframes\", 1]", "sequence"),
        ("\"x\"", "string \"x\""),
        ("true", "boolean `true`"),
    ] {
        let e = parse(text).unwrap_err();
        assert!(
            e.ends_with(&format!(
                ": invalid type: {found}, expected {WHAT_A_FILE_IS}"
            )),
            "{text}: {e}"
        );
    }
}

/// Inner values of the wrong type say what they should be, not the name of
/// a type inside the loader.
#[test]
fn a_value_of_the_wrong_type_says_what_it_should_be() {
    for (from, to, want) in [
        (
            "\"nodes\": [\n",
            "\"nodes\": [ 42,\n",
            "invalid type: integer `42`, expected a node: { \"name\": ..., \"mesh\": { ... }, \
             \"children\": [ ... ] }",
        ),
        (
            "\"mesh\": { \"shape\": \"cube\" }",
            "\"mesh\": 7",
            "invalid type: integer `7`, expected a mesh: { \"shape\": ..., \"shader\": ..., \
             \"params\": { ... } }",
        ),
        (
            "\"base\": {}",
            "\"base\": 5",
            "invalid type: integer `5`, expected a transform: { \"translation\": [x, y, z], \
             \"rotation_deg\": [x, y, z], \"scale\": [x, y, z] }",
        ),
        (
            "\"keyframes\": [",
            "\"keyframes\": [ 7,",
            "invalid type: integer `7`, expected a keyframe: { \"frame\": N, \"nodes\": \
             { \"node name\": { ... }, ... } }",
        ),
        (
            "\"fps\": 24,",
            "\"fps\": 24, \"camera\": \"front\",",
            "invalid type: string \"front\", expected a camera: { \"eye\": [x, y, z], \"target\": \
             [x, y, z], \"fov_deg\": 40 }",
        ),
        (
            "\"fps\": 24,",
            "\"fps\": 24, \"light\": true,",
            "invalid type: boolean `true`, expected a light: { \"position\": [x, y, z] }",
        ),
        (
            "\"frame\": 12",
            "\"frame\": 1.5",
            "invalid type: floating point `1.5`, expected a whole frame number",
        ),
        (
            "\"frame\": 12",
            "\"frame\": \"12\"",
            "invalid type: string \"12\", expected a whole frame number",
        ),
    ] {
        let e = parse(&with(from, to)).unwrap_err();
        assert!(e.ends_with(want), "{to}: {e}");
        assert!(!e.contains("struct") && !e.contains("V1"), "{e}");
    }
    // A whole number written as a float is a frame all the same.
    let a = parse(&with("\"frame\": 12", "\"frame\": 12.0")).unwrap();
    assert_eq!(a.timeline.frames(), &[0, 12]);
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let with_bom = format!("\u{feff}{GOOD}");
    assert_eq!(parse(&with_bom).unwrap(), parse(GOOD).unwrap());
    let dir = scratch("bom");
    let path = dir.join("bom.json");
    fs::write(&path, with_bom.as_bytes()).unwrap();
    assert_eq!(keyframe::load(&path).unwrap(), parse(GOOD).unwrap());
    // Only at the start: elsewhere it is not JSON.
    let e = parse(&GOOD.replacen("\"fps\"", "\u{feff}\"fps\"", 1)).unwrap_err();
    assert_eq!(e, "test.json:4:3: key must be a string");
}

#[test]
fn wrong_format_or_version() {
    assert_err(
        &with("inbetween-keyframes", "blender"),
        &["not an inbetween keyframe file", "\"blender\""],
    );
    assert_err(
        &with("\"format\": \"inbetween-keyframes\",", ""),
        &["no \"format\""],
    );
    assert_err(
        &with("\"version\": 1", "\"version\": 7"),
        &["version 7 is not supported", "reads versions 1 to 6"],
    );
    assert_err(&with("\"version\": 1,", ""), &["no \"version\""]);
}

#[test]
fn node_name_problems() {
    assert_err(
        &with("\"name\": \"arm\"", "\"name\": \"base\""),
        &["`base` is used twice"],
    );
    assert_err(
        &with("\"arm\": { \"translation\"", "\"elbow\": { \"translation\""),
        &["frame 0: unknown node `elbow`"],
    );
    assert_err(
        &with("\"base\": {}, ", ""),
        &["frame 0 has no transform for node `base`"],
    );
    assert_err(
        &with("\"base\": {}, ", "\"arm\": {}, "),
        &["frame 0 lists node `arm` twice"],
    );
    assert_err(
        &with("\"name\": \"arm\"", "\"name\": \"\""),
        &["empty name"],
    );
}

#[test]
fn frame_problems() {
    assert_err(
        &with("\"frame\": 0", "\"frame\": 3"),
        &["no keyframe at frame 0"],
    );
    assert_err(
        &with("\"frame\": 12", "\"frame\": -12"),
        &["frame -12 is negative"],
    );
    assert_err(
        &with("\"frame\": 12", "\"frame\": 0"),
        &["two keyframes at frame 0"],
    );
    assert_err(
        &with("\"frame\": 12", "\"frame\": 1.5"),
        &["test.json:", "invalid type"],
    );
    assert_err(
        &with("\"frame\": 12", "\"frame\": 99999999999"),
        &["beyond the last allowed frame"],
    );
    assert_err(
        &with("\"fps\": 24,", "\"fps\": 24, \"length\": 5,"),
        &["length 5 ends before the keyframe at frame 12"],
    );
}

#[test]
fn numbers_must_be_finite_and_fps_positive() {
    assert_err(
        &with("[0, 1, 0]", "[0, 1e39, 0]"),
        &["node `arm`, translation", "not a finite number"],
    );
    assert_err(
        &with("[0, 1, 0]", "[0, 1e999, 0]"),
        &["test.json:", "number out of range"],
    );
    assert_err(&with("[0, 1, 0]", "[0, NaN, 0]"), &["test.json:"]);
    assert_err(
        &with("\"fps\": 24", "\"fps\": 0"),
        &["fps must be a positive number, not 0"],
    );
    assert_err(
        &with("\"fps\": 24", "\"fps\": -3"),
        &["fps must be a positive number"],
    );
}

#[test]
fn unknown_shader_shape_or_parameter() {
    assert_err(
        &with("\"shader\": \"fire\"", "\"shader\": \"smoke\""),
        &["unknown variant `smoke`", "fire"],
    );
    assert_err(
        &with("\"shape\": \"cube\"", "\"shape\": \"teapot\""),
        &["unknown variant `teapot`", "torus"],
    );
    assert_err(
        &with("\"speed\": 2", "\"sped\": 2"),
        &["node `arm`", "no parameter `sped`"],
    );
    assert_err(
        &with("\"speed\": 2", "\"speed\": [2, 2]"),
        &["`speed` is a single number"],
    );
    assert_err(&with("\"speed\": 2", "\"speed\": 400"), &["outside"]);
    assert_err(
        &with("\"speed\": 2", "\"speed\": \"fast\""),
        &["must be a number or [r, g, b]"],
    );
    assert_err(
        &with("\"fps\": 24", "\"fps\": 24, \"colour\": 1"),
        &["unknown field `colour`"],
    );
}

#[test]
fn deep_nesting_and_huge_files_fail_cleanly() {
    // Arrays as a parameter's value, under seven levels of objects and
    // arrays: 127 levels in all are read (and the value refused), 128 are not.
    let nested = |levels: usize| {
        let n = levels - 7;
        with(
            "\"speed\": 2",
            &format!("\"speed\": {}{}", "[".repeat(n), "]".repeat(n)),
        )
    };
    assert_err(
        &nested(keyframe::MAX_NESTING),
        &["parameter `speed` must hold numbers"],
    );
    let too_deep = format!("JSON nested deeper than {} levels", keyframe::MAX_NESTING);
    for levels in [keyframe::MAX_NESTING + 1, 100_000] {
        let e = parse(&nested(levels)).unwrap_err();
        assert!(e.ends_with(&too_deep), "{e}");
    }
    // A node chain: two levels per generation under two at the top.
    let chain = |depth: usize| {
        let mut nodes = String::from("{ \"name\": \"n0\" }");
        let mut key = String::from("\"n0\": {}");
        for i in 1..depth {
            nodes = format!("{{ \"name\": \"n{i}\", \"children\": [{nodes}] }}");
            key.push_str(&format!(", \"n{i}\": {{}}"));
        }
        format!(
            "{{ \"format\": \"inbetween-keyframes\", \"version\": 1, \"nodes\": [{nodes}], \"keyframes\": [{{ \"frame\": 0, \"nodes\": {{ {key} }} }}] }}"
        )
    };
    assert_eq!(parse(&chain(63)).unwrap().timeline.scene().len(), 63);
    for n in [64, 5000] {
        let e = parse(&chain(n)).unwrap_err();
        assert!(e.ends_with(&too_deep), "{e}");
        assert!(!e.contains("recursion limit"), "{e}");
    }

    let dir = scratch("huge");
    let path = dir.join("huge.json");
    let f = fs::File::create(&path).unwrap();
    f.set_len(inbetween::formats::MAX_FILE_BYTES + 1).unwrap(); // sparse: no disk used
    let e = keyframe::load(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: file is 1073741825 bytes; keyframe files are limited to 1024 MiB",
            path.display()
        )
    );
}

#[test]
fn missing_and_non_utf8_files() {
    let dir = scratch("missing");
    let nope = dir.join("nope.json");
    let e = keyframe::load(&nope).unwrap_err();
    assert!(
        matches!(&e.problem, keyframe::Problem::Read(io) if io.kind() == std::io::ErrorKind::NotFound)
    );
    assert_eq!(
        e.to_string(),
        format!(
            "{}: cannot read: No such file or directory (os error 2)",
            nope.display()
        )
    );
    let bin = dir.join("bin.json");
    fs::write(&bin, [0xff, 0xfe, 0x00]).unwrap();
    let e = keyframe::load(&bin).unwrap_err();
    assert!(matches!(e.problem, keyframe::Problem::NotUtf8));
    assert_eq!(e.to_string(), format!("{}: not UTF-8 text", bin.display()));
}

#[test]
fn the_shipped_examples_load_and_round_trip() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let mut n = 0;
    for entry in fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let a = keyframe::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                a.timeline.frames().len() >= 4,
                "{}: four or more keyframes",
                path.display()
            );
            let gaps: Vec<u32> = a
                .timeline
                .frames()
                .windows(2)
                .map(|w| w[1] - w[0])
                .collect();
            assert!(
                gaps.iter().any(|g| *g != gaps[0]),
                "{}: uneven spacing",
                path.display()
            );
            let back = keyframe::parse(&keyframe::to_text(&a), &path).unwrap();
            assert_eq!(back, a);
            n += 1;
        }
    }
    assert!(n >= 3, "at least three example animations");
}

fn arb_timeline() -> impl Strategy<Value = Document> {
    let t = (
        prop::array::uniform3(-1e3f32..1e3),
        prop::array::uniform3(-360f32..360.0),
        prop::array::uniform3(-5f32..5.0),
    )
        .prop_map(|(t, r, s)| Transform {
            translation: t.into(),
            rotation_deg: r.into(),
            scale: s.into(),
        });
    (
        1usize..6,
        prop::collection::btree_set(1u32..500, 0..5),
        prop::collection::vec(t, 36),
        0.5f32..120.0,
        any::<bool>(),
        prop::sample::select(Shader::ALL.to_vec()),
    )
        .prop_map(|(n, frames, ts, fps, aware, shader)| {
            let mut scene = Scene::new();
            for i in 0..n {
                let mesh = (i % 2 == 0).then(|| inbetween::anim::Mesh {
                    shape: Shape::ALL[i % Shape::ALL.len()].into(),
                    material: Material::new(shader),
                });
                scene
                    .add(&format!("node {i}"), i.checked_sub(1), mesh)
                    .unwrap();
            }
            let key = |k: usize| {
                (0..n)
                    .map(|i| ts[(k * n + i) % ts.len()])
                    .collect::<Vec<_>>()
            };
            let mut tl = Timeline::new(scene, key(0)).unwrap();
            for (k, f) in frames.into_iter().enumerate() {
                tl.set_keyframe(f, key(k + 1)).unwrap();
            }
            tl.set_fps(fps).unwrap();
            tl.set_tangents(if aware {
                Tangents::TimeAware
            } else {
                Tangents::Uniform
            });
            Document::from(tl)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn save_then_load_gives_the_same_animation(a in arb_timeline()) {
        let dir = scratch("roundtrip");
        let path = dir.join("anim.json");
        keyframe::save(&a, &path).unwrap();
        let back = keyframe::load(&path).unwrap();
        prop_assert_eq!(&back, &a);
    }
}

#[test]
fn a_failed_save_leaves_the_old_file_and_no_temporary() {
    let dir = scratch("failed_save");
    let path = dir.join("anim.json");
    fs::write(&path, GOOD).unwrap();
    // The writer fails halfway through.
    let e = keyframe::atomic_write(&path, |f| {
        f.write_all(b"{ \"format\": \"inbet")?;
        Err(std::io::Error::other("disk on fire"))
    })
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        format!("{}: cannot save (writing: disk on fire)", path.display())
    );
    assert_eq!(fs::read_to_string(&path).unwrap(), GOOD);
    assert_eq!(
        fs::read_dir(&dir).unwrap().count(),
        1,
        "temporary file left behind"
    );

    // The temporary file cannot be created (a folder is in its way).
    let blocker = dir.join(format!(".anim.json.tmp-{}", std::process::id()));
    fs::create_dir(&blocker).unwrap();
    let a = parse(GOOD).unwrap();
    let e = keyframe::save(&a, &path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}: cannot save (creating a temporary file: ",
            path.display()
        )),
        "{e}"
    );
    assert_eq!(fs::read_to_string(&path).unwrap(), GOOD);
    fs::remove_dir(&blocker).unwrap();

    // A folder that does not exist.
    let missing = dir.join("no/such/dir/anim.json");
    let e = keyframe::save(&a, &missing).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: cannot save (creating a temporary file: No such file or directory (os error 2))",
            missing.display()
        )
    );

    // And a save that works replaces the file.
    keyframe::save(&a, &path).unwrap();
    assert_eq!(keyframe::load(&path).unwrap(), a);
}

#[test]
fn an_animated_camera_is_keyed_in_every_keyframe() {
    let cam = |x: f32| {
        format!(r#""camera": {{"eye": [{x}, 2, 8], "target": [0, 1, 0], "fov_deg": 35}}, "#)
    };
    let keyed = with(
        r#"{ "frame": 0, "#,
        &format!(r#"{{ "frame": 0, {}"#, cam(0.0)),
    );
    let keyed = keyed.replace(
        r#"{ "frame": 12, "#,
        &format!(r#"{{ "frame": 12, {}"#, cam(4.0)),
    );
    let doc = parse(&keyed).unwrap();
    let tl = &doc.timeline;
    assert!(tl.camera_keyed());
    let mid = tl.camera_at(6, Interpolation::Linear).unwrap();
    assert_eq!(mid.eye, [2.0, 2.0, 8.0]);
    assert_eq!(mid.fov_deg, 35.0);
    // saved and read back the same
    let again = parse(&keyframe::to_text(&doc)).unwrap();
    assert_eq!(again, doc);
    // A keyframe without it, or a top-level camera beside it, is refused.
    let partial = with(
        r#"{ "frame": 0, "#,
        &format!(r#"{{ "frame": 0, {}"#, cam(0.0)),
    );
    assert_err(&partial, &["frame 12", "no camera", "every keyframe"]);
    let both = keyed.replace(
        r#""fps": 24,"#,
        r#""fps": 24, "camera": {"eye": [0, 0, 5], "target": [0, 0, 0]},"#,
    );
    assert_err(&both, &["top-level camera"]);
    let bad = keyed.replace(r#""fov_deg": 35}, "#, r#""fov_deg": 300}, "#);
    assert_err(&bad, &["frame 0", "camera", "fov_deg"]);
}

/// A chain of `n` nodes, each the child of the one before, without meshes.
fn chain_document(n: usize) -> Document {
    let mut scene = Scene::new();
    for i in 0..n {
        scene.add(&format!("n{i}"), i.checked_sub(1), None).unwrap();
    }
    Document::from(Timeline::new(scene, vec![Transform::default(); n]).unwrap())
}

/// The editor can build a hierarchy deeper than a file holds; saving it is
/// refused with the reason, since the file would not load again.
#[test]
fn saving_a_hierarchy_too_deep_to_load_is_refused() {
    let dir = scratch("too_deep");
    let path = dir.join("deep.json");
    keyframe::save(&chain_document(63), &path).unwrap();
    assert_eq!(keyframe::load(&path).unwrap(), chain_document(63));
    let e = keyframe::save(&chain_document(64), &path).unwrap_err();
    assert!(
        matches!(e.problem, keyframe::Problem::TooDeepToSave(129)),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        format!(
            "{}: the hierarchy nests 129 levels of JSON deep, more than the 127 a keyframe \
             file may hold (the file would not load again); flatten the deepest chain of nodes",
            path.display()
        )
    );
    assert_eq!(
        keyframe::load(&path).unwrap(),
        chain_document(63),
        "untouched"
    );
}

/// Saving as an editor does: a 0600 file stays 0600, and saving to a
/// symbolic link writes the file it points to.
#[test]
fn saving_keeps_the_mode_and_writes_through_symlinks() {
    use std::os::unix::fs::{PermissionsExt as _, symlink};
    let dir = scratch("mode_and_links");
    let a = parse(GOOD).unwrap();
    let real = dir.join("real.json");
    fs::write(&real, "old").unwrap();
    fs::set_permissions(&real, fs::Permissions::from_mode(0o600)).unwrap();
    symlink("real.json", dir.join("link.json")).unwrap();
    keyframe::save(&a, &dir.join("link.json")).unwrap();
    let link = fs::symlink_metadata(dir.join("link.json")).unwrap();
    assert!(link.file_type().is_symlink());
    assert_eq!(keyframe::load(&real).unwrap(), a);
    assert_eq!(
        fs::metadata(&real).unwrap().permissions().mode() & 0o777,
        0o600
    );
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 2, "no temporary left");
    // A folder is refused by name, and nothing changes.
    let e = keyframe::save(&a, &dir).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: cannot save (the path names a folder, not a file)",
            dir.display()
        )
    );
}

/// Every kind of line the saver writes: the layout is pinned, so that a
/// change to it is a decision and not an accident.
const LAYOUT_IN: &str = r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 24,
  "tangents": "time-aware",
  "camera": { "eye": [0.1, 2, 3.3333333], "target": [0, 0, 0], "fov_deg": 35 },
  "light": { "position": [1e-8, 1e20, -4.5] },
  "nodes": [
    { "name": "base", "mesh": { "shape": "cube" }, "children": [
      { "name": "arm", "mesh": { "shape": "sphere", "shader": "fire", "params": { "speed": 2, "color1": [1, 0, 0] } } },
      { "name": "an empty node with a rather long name that makes its keyframe line too long to fit" }
    ] }
  ],
  "keyframes": [
    { "frame": 0, "nodes": { "base": {}, "arm": { "translation": [0, 1, 0] }, "an empty node with a rather long name that makes its keyframe line too long to fit": { "translation": [0.1, 0.2, 0.3], "rotation_deg": [10, 20, 30] } } },
    { "frame": 12, "nodes": { "base": { "rotation_deg": [0, 90, 0] }, "arm": { "scale": [2, 2, 2] }, "an empty node with a rather long name that makes its keyframe line too long to fit": {} } }
  ]
}"#;

const LAYOUT_OUT: &str = r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 24.0,
  "length": 13,
  "tangents": "time-aware",
  "camera": { "eye": [0.1, 2.0, 3.3333333], "target": [0.0, 0.0, 0.0], "fov_deg": 35.0 },
  "light": { "position": [1e-8, 1e+20, -4.5] },
  "nodes": [
    {
      "name": "base",
      "mesh": {
        "shape": "cube",
        "shader": "lambert",
        "params": { "color": [0.8, 0.8, 0.8], "shininess": 32.0, "specular": 0.3 }
      },
      "children": [
        {
          "name": "arm",
          "mesh": {
            "shape": "sphere",
            "shader": "fire",
            "params": {
              "color1": [1.0, 0.0, 0.0],
              "speed": 2.0,
              "color2": [0.75, 0.08, 0.0],
              "scale": 1.0,
              "turbulence": 0.6,
              "crease": 0.5,
              "intensity": 1.4,
              "world_up": false,
              "seed": 0.0
            }
          }
        },
        { "name": "an empty node with a rather long name that makes its keyframe line too long to fit" }
      ]
    }
  ],
  "keyframes": [
    {
      "frame": 0,
      "nodes": {
        "base": {},
        "arm": { "translation": [0.0, 1.0, 0.0] },
        "an empty node with a rather long name that makes its keyframe line too long to fit": {
          "translation": [0.1, 0.2, 0.3],
          "rotation_deg": [10.0, 20.0, 30.0]
        }
      }
    },
    {
      "frame": 12,
      "nodes": {
        "base": { "rotation_deg": [0.0, 90.0, 0.0] },
        "arm": { "scale": [2.0, 2.0, 2.0] },
        "an empty node with a rather long name that makes its keyframe line too long to fit": {}
      }
    }
  ]
}
"#;

#[test]
fn the_saved_text_is_laid_out_as_pinned() {
    let doc = parse(LAYOUT_IN).unwrap();
    assert_eq!(keyframe::to_text(&doc), LAYOUT_OUT);
    // And it reads back as the same document, which saves as the same text.
    let back = parse(LAYOUT_OUT).unwrap();
    assert_eq!(back, doc);
    assert_eq!(keyframe::to_text(&back), LAYOUT_OUT);
    // save writes exactly that text.
    let dir = scratch("layout");
    keyframe::save(&doc, &dir.join("a.json")).unwrap();
    assert_eq!(fs::read_to_string(dir.join("a.json")).unwrap(), LAYOUT_OUT);
}

/// A line is kept on one line up to 120 bytes, key included, and no further.
#[test]
fn lines_wrap_past_120_bytes() {
    let text_for = |name_len: usize| {
        let name = "n".repeat(name_len);
        let mut scene = Scene::new();
        scene.add(&name, None, None).unwrap();
        let t = Transform {
            translation: Vec3::X,
            ..Transform::default()
        };
        let doc = Document::from(Timeline::new(scene, vec![t]).unwrap());
        keyframe::to_text(&doc)
    };
    // `        "nnn": { "translation": [1.0, 0.0, 0.0] }`: 8 + 2 + n + 2 + 34 bytes.
    let fits = 120 - 8 - 2 - 2 - 34;
    let text = text_for(fits);
    let line = text.lines().find(|l| l.contains("translation")).unwrap();
    assert_eq!(line.len(), 120, "{line}");
    assert!(
        line.ends_with("{ \"translation\": [1.0, 0.0, 0.0] }"),
        "{line}"
    );
    let text = text_for(fits + 1);
    let opening = format!("        \"{}\": {{", "n".repeat(fits + 1));
    let wrapped: Vec<&str> = text.lines().skip_while(|l| *l != opening).take(3).collect();
    assert_eq!(
        wrapped,
        [
            opening.as_str(),
            "          \"translation\": [1.0, 0.0, 0.0]",
            "        }"
        ]
    );
}

/// Every number is an f32 in memory: it is written in the shortest form that
/// reads back as the same f32 (0.1, not 0.10000000149011612), as serde_json
/// writes that decimal (a whole number with ".0", an exponent with its sign).
#[test]
fn numbers_are_written_in_their_shortest_form_and_read_back_exactly() {
    // Each value, and the translation [v, -v, 0] as the file writes it.
    let values: [(f32, &str); 8] = [
        (0.1, "[0.1, -0.1, 0.0]"),
        (1.0 / 3.0, "[0.33333334, -0.33333334, 0.0]"),
        (1e-8, "[1e-8, -1e-8, 0.0]"),
        (1e20, "[1e+20, -1e+20, 0.0]"),
        (-4.5, "[-4.5, 4.5, 0.0]"),
        (16_777_216.0, "[16777216.0, -16777216.0, 0.0]"),
        (f32::MAX, "[3.4028235e+38, -3.4028235e+38, 0.0]"),
        (f32::MIN_POSITIVE, "[1.1754944e-38, -1.1754944e-38, 0.0]"),
    ];
    let mut scene = Scene::new();
    scene.add("n", None, None).unwrap();
    for (i, (v, written)) in values.into_iter().enumerate() {
        // The expectation itself is right: its first number is v.
        let first = written[1..].split(',').next().unwrap();
        assert_eq!(first.parse::<f32>(), Ok(v), "{first}");
        let t = Transform {
            translation: Vec3::new(v, -v, 0.0),
            ..Transform::default()
        };
        let doc = Document::from(Timeline::new(scene.clone(), vec![t]).unwrap());
        let text = keyframe::to_text(&doc);
        let line = format!("\"translation\": {written}");
        assert!(text.contains(&line), "{i}: {v} as {written} in\n{text}");
        let back = parse(&text).unwrap();
        assert_eq!(
            back.timeline.keyframe(0).unwrap().transforms().unwrap()[0],
            t,
            "{v}"
        );
    }
}

/// What a file leaves out takes its documented default.
#[test]
fn what_a_file_leaves_out_takes_the_defaults() {
    let minimal = r#"{ "format": "inbetween-keyframes", "version": 1,
        "nodes": [ { "name": "a", "mesh": { "shape": "torus" } }, { "name": "b" } ],
        "keyframes": [ { "frame": 0, "nodes": { "a": {}, "b": {} } },
                       { "frame": 7, "nodes": { "a": {}, "b": {} } } ] }"#;
    let d = parse(minimal).unwrap();
    let tl = &d.timeline;
    assert_eq!(tl.fps(), 30.0, "fps 30");
    assert_eq!(tl.length(), 8, "the last keyframe + 1");
    assert_eq!(tl.tangents(), Tangents::Uniform);
    assert_eq!((d.camera, d.light), (None, None));
    let mesh = tl.scene().nodes()[0].mesh.unwrap();
    assert_eq!(mesh.shape, Shape::Torus.into());
    assert_eq!(
        mesh.material,
        Material::new(Shader::Lambert),
        "lambert, default parameters"
    );
    assert_eq!(tl.scene().nodes()[1].mesh, None);
    assert_eq!(tl.scene().nodes()[1].parent, None);
    for f in [0, 7] {
        for t in tl.keyframe(f).unwrap().transforms().unwrap() {
            assert_eq!(t.translation, Vec3::ZERO);
            assert_eq!(t.rotation_deg, Vec3::ZERO);
            assert_eq!(t.scale, Vec3::ONE);
        }
    }
    // And a saved default shows as what it is.
    let text = keyframe::to_text(&d);
    assert!(
        text.contains("\"fps\": 30.0,\n  \"length\": 8,\n  \"nodes\""),
        "{text}"
    );
}

#[test]
fn length_is_kept_and_clamped_to_the_frame_limit() {
    let length = |l: u64| {
        parse(&with(
            "\"fps\": 24,",
            &format!("\"fps\": 24, \"length\": {l},"),
        ))
        .map(|d| d.timeline.length())
    };
    assert_eq!(length(13), Ok(13), "just past the last keyframe");
    assert_eq!(length(500), Ok(500));
    assert_eq!(length(keyframe::MAX_FRAME + 1), Ok(100_000_001));
    assert_eq!(length(200_000_000), Ok(100_000_001), "clamped");
    assert_eq!(length(u64::MAX), Ok(100_000_001), "clamped");
}

/// The smallest file: short lists of objects are expanded all the same.
#[test]
fn the_smallest_file_is_laid_out_as_pinned() {
    let mut scene = Scene::new();
    scene.add("a", None, None).unwrap();
    let doc = Document::from(Timeline::new(scene, vec![Transform::default()]).unwrap());
    assert_eq!(
        keyframe::to_text(&doc),
        r#"{
  "format": "inbetween-keyframes",
  "version": 1,
  "fps": 30.0,
  "length": 1,
  "nodes": [
    { "name": "a" }
  ],
  "keyframes": [
    {
      "frame": 0,
      "nodes": {
        "a": {}
      }
    }
  ]
}
"#
    );
}

/// The last allowed frame is allowed: the check is "beyond", not "at".
#[test]
fn a_keyframe_at_the_last_allowed_frame_loads() {
    let text = with(
        "\"frame\": 12",
        &format!("\"frame\": {}", keyframe::MAX_FRAME),
    );
    let doc = parse(&text).unwrap();
    assert_eq!(u64::from(doc.timeline.last_frame()), keyframe::MAX_FRAME);
    assert_eq!(u64::from(doc.timeline.length()), keyframe::MAX_FRAME + 1);
}

/// A version 3 file: a triangle skinned to the node `bone`.
fn skinned_file(version: u32, skin: &str) -> String {
    format!(
        r#"{{ "format": "inbetween-keyframes", "version": {version},
  "meshes": [ {{ "name": "tri", "placement": {{ "translation": [0, 0, 0], "scale": [1, 1, 1] }},
      "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
      "triangles": [[0, 1, 2]], "skin": {skin} }} ],
  "nodes": [ {{ "name": "bone" }}, {{ "name": "body", "mesh": {{ "custom": 0 }} }} ],
  "keyframes": [ {{ "frame": 0, "nodes": {{ "bone": {{}}, "body": {{}} }} }} ] }}"#
    )
}

const IDENTITY: &str = "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]";

fn skin_json(joints: &str, ibm: &str, vj: &str, vw: &str) -> String {
    format!(
        r#"{{ "joints": {joints}, "inverse_bind": {ibm}, "vertex_joints": {vj}, "vertex_weights": {vw} }}"#
    )
}

#[test]
fn skins_load_in_version_3_and_every_fault_is_named() {
    let good = skin_json(
        r#"["bone"]"#,
        &format!("[{IDENTITY}]"),
        "[[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]",
        "[[1, 0, 0, 0], [1, 0, 0, 0], [0.5, 0.5, 0, 0]]",
    );
    let doc = keyframe::parse(&skinned_file(3, &good), Path::new("test.json")).unwrap();
    let skin = doc.timeline.scene().meshes()[0].skin.clone().unwrap();
    assert_eq!(skin.joints, ["bone"]);
    assert_eq!(skin.influences[2].weights, [0.5, 0.5, 0.0, 0.0]);
    let cases: Vec<(String, &str)> = vec![
        (
            skinned_file(2, &good),
            "a mesh's \"skin\" needs version 3 (this file says version 2)",
        ),
        (
            skinned_file(3, &good.replace(r#"["bone"]"#, r#"["elbow"]"#)),
            "mesh 0 `tri`: its skin's joint `elbow` is not a node",
        ),
        (
            skinned_file(3, &good.replace("[0.5, 0.5, 0, 0]", "[0, 0, 0, 0]")),
            "mesh 0 `tri`: vertex 2's weights [0.0, 0.0, 0.0, 0.0] must be at least 0 and not all 0",
        ),
        (
            skinned_file(3, &good.replace("[0.5, 0.5, 0, 0]", "[0.5, -0.5, 0, 0]")),
            "vertex 2's weights [0.5, -0.5, 0.0, 0.0] must be at least 0",
        ),
        (
            skinned_file(3, &good.replacen("[0, 0, 0, 0]", "[2, 0, 0, 0]", 1)),
            "mesh 0 `tri`: vertex 0 names joint 2, but the skin has 1",
        ),
        (
            skinned_file(3, &good.replacen("[0, 0, 0, 0], ", "", 1)),
            "mesh 0 `tri`: 2 vertex_joints for 3 positions",
        ),
        (
            skinned_file(3, &good.replace(&format!("[{IDENTITY}]"), "[]")),
            "mesh 0 `tri`: 0 inverse bind matrices for 1 joints",
        ),
    ];
    for (text, want) in cases {
        let e = keyframe::parse(&text, Path::new("test.json"))
            .expect_err(want)
            .to_string();
        assert!(
            e.starts_with("test.json") && e.contains(want),
            "`{e}` should say `{want}`"
        );
    }
    let singular = skinned_file(
        3,
        &good.replace(IDENTITY, "[0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]"),
    );
    let e = keyframe::parse(&singular, Path::new("test.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the inverse bind matrix of joint `bone` is not finite and invertible"),
        "{e}"
    );
    // A skin saves as version 3 and comes back the same.
    let dir = std::env::temp_dir().join("inbetween-file-format-skin");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("skin.json");
    keyframe::save(&doc, &path).unwrap();
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .contains("\"version\": 3")
    );
    assert_eq!(keyframe::load(&path).unwrap(), doc);
}

/// Clips came in with version 3: a file of whole-scene keys and clips is
/// written as version 3 and read back with them; the same file saying
/// version 2 is refused, naming what needs 3.
#[test]
fn clips_are_version_3_and_refused_below() {
    use inbetween::anim::{Clip, Clips};
    let mut doc = Document::demo();
    let walk = Clip::of("walk", &doc.timeline);
    let mut idle = Clip::of("idle", &doc.timeline);
    idle.keys.truncate(1);
    idle.length = 12;
    doc.clips = Clips {
        active: 0,
        all: vec![walk, idle],
    };
    doc.play_clip("idle").unwrap();
    let text = keyframe::to_text(&doc);
    assert!(
        text.contains("\"version\": 3"),
        "clips alone need version 3"
    );
    let back = keyframe::parse(&text, Path::new("clips.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.clip_names(), ["walk", "idle"]);
    assert_eq!(back.active_clip(), Some("idle"));
    assert_eq!(back.timeline.length(), 12);
    let old = text.replace("\"version\": 3", "\"version\": 2");
    let e = keyframe::parse(&old, Path::new("old.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("old.json") && e.contains("\"clips\" need version 3 (this file says version 2)"),
        "{e}"
    );
    // Clips without the played one named are refused as well.
    let mut value: serde_json::Value = serde_json::from_str(&old).unwrap();
    assert!(value.as_object_mut().unwrap().remove("clip").is_some());
    let e = keyframe::parse(&value.to_string(), Path::new("old.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("need version 3 (this file says version 2)"),
        "{e}"
    );
}

/// Version 4 (keys of some nodes, key shapes) is written wherever the
/// document needs it: for the timeline's keys or shapes, or another
/// clip's; each such document reads back as it was. A clip's frame 0
/// missing a node (added since the clip was played) holds it at the
/// timeline's frame-0 transform.
#[test]
fn version_4_is_written_for_partial_keys_or_shapes_anywhere() {
    use inbetween::anim::{Clip, Clips, KeyShape};
    let base = Document::demo();
    assert!(
        !keyframe::to_text(&base).contains("\"version\": 4"),
        "the demo alone needs no version 4"
    );
    let tl = &base.timeline;
    let node = 1;
    let name = tl.scene().nodes()[node].name.clone();
    let other = tl.scene().nodes()[2].name.clone();
    let f = tl.node_frames(node)[1];
    let eased = KeyShape {
        tension: 0.5,
        ..KeyShape::DEFAULT
    };
    let with_clip = |change: &dyn Fn(&mut Clip)| {
        let mut d = base.clone();
        // The played clip's slot is empty: the timeline holds it.
        let mut walk = Clip::of("walk", tl);
        walk.keys.clear();
        walk.length = 0;
        let mut idle = Clip::of("idle", tl);
        change(&mut idle);
        d.clips = Clips {
            active: 0,
            all: vec![walk, idle],
        };
        d
    };
    let mut partial = base.clone();
    partial.timeline.unkey_nodes(f, &[node]).unwrap();
    let mut shaped = base.clone();
    shaped.timeline.set_key_shape(f, node, eased).unwrap();
    let clip_shaped = with_clip(&|c| c.shapes.push((f, name.clone(), eased)));
    let clip_partial = with_clip(&|c| c.keys[1].1.retain(|(n, _)| *n == name));
    for (what, doc) in [
        ("the timeline's keys", &partial),
        ("the timeline's shapes", &shaped),
        ("another clip's shapes", &clip_shaped),
        ("another clip's keys", &clip_partial),
    ] {
        let text = keyframe::to_text(doc);
        assert!(text.contains("\"version\": 4"), "{what}");
        let back =
            keyframe::parse(&text, Path::new("v4.json")).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(back.clips.all.len(), doc.clips.all.len(), "{what}");
        for (a, b) in back.clips.all.iter().zip(&doc.clips.all) {
            assert_eq!(a.keys.len(), b.keys.len(), "{what}: {}", a.name);
            for (x, y) in a.keys.iter().zip(&b.keys) {
                assert_eq!(x, y, "{what}: {}", a.name);
            }
            assert_eq!(a.shapes, b.shapes, "{what}: {}", a.name);
            assert_eq!((a.fps, a.length), (b.fps, b.length), "{what}: {}", a.name);
        }
        assert!(back == *doc, "{what}");
    }
    let mut missing = clip_partial.clone();
    missing.clips.all[1].keys[0].1.retain(|(n, _)| *n != other);
    let back = keyframe::parse(&keyframe::to_text(&missing), Path::new("v4.json")).unwrap();
    assert_eq!(
        back, clip_partial,
        "frame 0 of the clip holds the node again"
    );
}

/// A clip the timeline does not play keeps its shape-key weights through
/// the file: Blender's morph.glb as two clips, the other one's weights
/// changed, saved while the second plays, read, and the first played back.
#[test]
fn the_other_clips_keep_their_weights_through_the_file() {
    use inbetween::anim::{Clip, Clips};
    use inbetween::formats::{gltf::Options, open};
    let glb = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/blender/morph.glb");
    let mut doc = open::import(&glb, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .document;
    let first = Clip::of("first", &doc.timeline);
    assert!(!first.weights.is_empty(), "morph.glb keys its weights");
    let mut second = first.clone();
    second.name = "second".into();
    for w in &mut second.weights {
        w.2.iter_mut().for_each(|x| *x = 0.5);
    }
    doc.clips = Clips {
        active: 0,
        all: vec![first.clone(), second],
    };
    doc.play_clip("second").unwrap();
    let text = keyframe::to_text(&doc);
    let mut back =
        keyframe::parse(&text, Path::new("morph.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.active_clip(), Some("second"));
    back.play_clip("first").unwrap();
    let scene = back.timeline.scene();
    for (f, name, w) in &first.weights {
        let n = scene.index_of(name).unwrap();
        assert_eq!(
            back.timeline.keyframe(*f).unwrap().weights(n),
            &w[..],
            "{name} at {f}"
        );
    }
}
