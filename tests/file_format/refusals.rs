//! Files the loader refuses, each with a message that says where and why,
//! and the cases at the border that load.

use std::fs;

use inbetween::formats::keyframe;

use super::{assert_err, parse, scratch, with};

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
             \"params\": { ... }, \"alpha\": ... }",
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
        &with("\"version\": 1", "\"version\": 9"),
        &["version 9 is not supported", "reads versions 1 to 8"],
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
