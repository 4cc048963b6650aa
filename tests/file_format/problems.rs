//! Every check of the loader has its own [`keyframe::Problem`] variant and
//! its whole message, case by case.

use std::path::Path;

use inbetween::common::material::{ParamError, ParamValueError};
use inbetween::formats::keyframe;

use super::with;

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
            with("\"version\": 1", "\"version\": 9"),
            |p| matches!(p, P::UnsupportedVersion(_)),
            "file version 9 is not supported; this build reads versions 1 to 8",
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
