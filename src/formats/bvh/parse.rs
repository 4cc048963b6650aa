//! A BVH file's text as data: the HIERARCHY's joints (name, parent, OFFSET,
//! CHANNELS in the file's order, End Sites) and the MOTION's frames, every
//! problem an error naming its line. Read without recursion (an explicit
//! stack), so a file nested a million deep is refused, not a stack overflow.
//!
//! The grammar, as the format's authors (Biovision) and every exporter
//! since write it: `HIERARCHY`, then one or more `ROOT name { ... }`; in a
//! joint's braces `OFFSET x y z`, `CHANNELS n c1 .. cn` (each of
//! `Xposition Yposition Zposition Xrotation Yrotation Zrotation` at most
//! once), `JOINT name { ... }` and `End Site { OFFSET x y z }`; then
//! `MOTION`, `Frames: n`, `Frame Time: t` and one line of values per frame,
//! the channels of every joint in the order the HIERARCHY declared them.
//! Keywords are read in any case; a name is the rest of its line.

use glam::DVec3;

/// Joints above this are refused: a skin's joint index is 16 bits.
pub const MAX_JOINTS: usize = u16::MAX as usize;

/// Values (frames × channels) above this are refused before they are kept:
/// 800 MB of them.
pub const MAX_VALUES: usize = 100_000_000;

/// One of the six channels a joint may have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Position along axis 0, 1 or 2.
    Position(usize),
    /// Rotation in degrees about axis 0, 1 or 2.
    Rotation(usize),
}

impl Channel {
    fn named(word: &str) -> Option<Channel> {
        let w = word.to_ascii_lowercase();
        let axis = match w.as_bytes().first()? {
            b'x' => 0,
            b'y' => 1,
            b'z' => 2,
            _ => return None,
        };
        match &w[1..] {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

/// A joint of the HIERARCHY.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    /// The joint it hangs from (an index into [`Bvh::joints`], always
    /// before it), or None for a ROOT.
    pub parent: Option<usize>,
    /// Where it sits in its parent's frame at rest (OFFSET).
    pub offset: DVec3,
    /// Its channels, in the file's order.
    pub channels: Vec<Channel>,
    /// Where its first channel's value is on a MOTION line.
    pub first: usize,
    /// The OFFSETs of its End Sites: where its bone ends, when it has no
    /// joint below it.
    pub ends: Vec<DVec3>,
    /// The line that names it (1-based).
    pub line: usize,
}

/// A whole BVH file.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// In the file's order: a parent always before its children.
    pub joints: Vec<Joint>,
    /// Seconds per frame (`Frame Time`), positive.
    pub frame_time: f64,
    /// The frames: `channels` values each, frame after frame.
    pub values: Vec<f64>,
    /// Values on each MOTION line: every joint's channels.
    pub channels: usize,
}

impl Bvh {
    /// How many frames the MOTION has.
    pub fn frames(&self) -> usize {
        self.values.len().checked_div(self.channels).unwrap_or(0)
    }

    /// Frame `f`'s values.
    pub fn frame(&self, f: usize) -> &[f64] {
        &self.values[f * self.channels..(f + 1) * self.channels]
    }
}

/// What is wrong, and on which line (1-based).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    pub line: usize,
    pub detail: String,
}

type Result<T> = std::result::Result<T, ParseError>;

/// Words of the text with the line each is on; a name can take the rest of
/// its line.
struct Cursor<'a> {
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'a>>>,
    /// The rest of the current line, and its number.
    rest: &'a str,
    line: usize,
}

impl<'a> Cursor<'a> {
    fn new(text: &'a str) -> Self {
        Cursor {
            lines: text.lines().enumerate().peekable(),
            rest: "",
            line: 0,
        }
    }

    fn error(&self, detail: impl Into<String>) -> ParseError {
        ParseError {
            line: self.line.max(1),
            detail: detail.into(),
        }
    }

    /// Moves to a line with something left on it; false at the end.
    fn fill(&mut self) -> bool {
        while self.rest.trim().is_empty() {
            match self.lines.next() {
                Some((i, l)) => {
                    self.line = i + 1;
                    self.rest = l;
                }
                None => return false,
            }
        }
        true
    }

    /// The next word, or None at the end of the text.
    fn word(&mut self) -> Option<&'a str> {
        if !self.fill() {
            return None;
        }
        let s = self.rest.trim_start();
        let end = s.find(char::is_whitespace).unwrap_or(s.len());
        self.rest = &s[end..];
        Some(&s[..end])
    }

    /// The next word, which the file must have (`what` says what for).
    fn expect_word(&mut self, what: &str) -> Result<&'a str> {
        self.word()
            .ok_or_else(|| self.error(format!("the file ends where {what} was expected")))
    }

    /// The next word, which must be `keyword` (in any case).
    fn keyword(&mut self, keyword: &str) -> Result<()> {
        let w = self.expect_word(&format!("`{keyword}`"))?;
        if w.eq_ignore_ascii_case(keyword) {
            Ok(())
        } else {
            Err(self.error(format!("expected `{keyword}`, found `{w}`")))
        }
    }

    /// The rest of the current line as a joint's name, and whether a `{`
    /// ended it.
    fn name(&mut self, of: &str) -> Result<(String, bool)> {
        let mut name = self.rest.trim();
        self.rest = "";
        let brace = name.ends_with('{');
        if brace {
            name = name[..name.len() - 1].trim_end();
        }
        if name.is_empty() {
            return Err(self.error(format!("{of} has no name")));
        }
        Ok((name.to_string(), brace))
    }

    /// The value after `label:` (in any case): on the same word
    /// (`Frames:7`) or the next.
    fn labelled(&mut self, label: &str, what: &str) -> Result<&'a str> {
        let w = self.expect_word(&format!("`{label}:`"))?;
        match w.split_once(':') {
            Some((k, "")) if k.eq_ignore_ascii_case(label) => self.expect_word(what),
            Some((k, value)) if k.eq_ignore_ascii_case(label) => Ok(value),
            _ => Err(self.error(format!("expected `{label}:`, found `{w}`"))),
        }
    }

    /// A finite number (`what` says what for).
    fn number(&mut self, what: &str) -> Result<f64> {
        let w = self.expect_word(what)?;
        number(w).ok_or_else(|| {
            self.error(format!(
                "{what}: `{w}` is not a number of at most 1e9 in size"
            ))
        })
    }

    fn offset(&mut self) -> Result<DVec3> {
        Ok(DVec3::new(
            self.number("OFFSET x")?,
            self.number("OFFSET y")?,
            self.number("OFFSET z")?,
        ))
    }

    /// The lines not yet read, with their numbers; the current line's rest
    /// must be empty.
    fn remaining_lines(self) -> impl Iterator<Item = (usize, &'a str)> {
        self.lines.map(|(i, l)| (i + 1, l))
    }
}

/// Values larger than this are refused: no offset, position or angle is a
/// billion, and sums and products of such values stay finite in `f32`.
pub const MAX_VALUE: f64 = 1e9;

/// A decimal number (Rust's `f64` syntax) of at most [`MAX_VALUE`] in size
/// (`nan` and `inf` refused).
fn number(word: &str) -> Option<f64> {
    word.parse::<f64>().ok().filter(|v| v.abs() <= MAX_VALUE)
}

/// Parses a BVH file's text.
pub fn parse(text: &str) -> Result<Bvh> {
    let mut c = Cursor::new(text.strip_prefix('\u{feff}').unwrap_or(text));
    c.keyword("HIERARCHY")?;
    let mut joints: Vec<Joint> = Vec::new();
    let mut channels = 0usize;
    // The joints whose braces are open, innermost last.
    let mut open: Vec<usize> = Vec::new();
    loop {
        let w = c.expect_word(if open.is_empty() {
            "`ROOT` or `MOTION`"
        } else {
            "`}`"
        })?;
        let upper = w.to_ascii_uppercase();
        match (upper.as_str(), open.last().copied()) {
            ("MOTION", None) if !joints.is_empty() => break,
            ("ROOT", None) | ("JOINT", Some(_)) => {
                if joints.len() == MAX_JOINTS {
                    return Err(c.error(format!(
                        "more than {MAX_JOINTS} joints; inbetween reads at most that many"
                    )));
                }
                let line = c.line;
                let (name, brace) = c.name(&upper)?;
                if !brace {
                    c.keyword("{")?;
                }
                joints.push(Joint {
                    name,
                    parent: open.last().copied(),
                    offset: DVec3::ZERO,
                    channels: Vec::new(),
                    first: channels,
                    ends: Vec::new(),
                    line,
                });
                open.push(joints.len() - 1);
            }
            ("OFFSET", Some(j)) => joints[j].offset = c.offset()?,
            ("CHANNELS", Some(j)) => {
                let list = read_channels(&mut c)?;
                let joint = &mut joints[j];
                if !joint.channels.is_empty() {
                    return Err(c.error(format!("`{}` has a second CHANNELS", joint.name)));
                }
                joint.first = channels;
                channels += list.len();
                joint.channels = list;
            }
            ("END", Some(j)) => {
                c.keyword("Site")?;
                c.keyword("{")?;
                c.keyword("OFFSET")?;
                let end = c.offset()?;
                c.keyword("}")?;
                joints[j].ends.push(end);
            }
            ("}", Some(_)) => {
                open.pop();
            }
            ("{", _) => return Err(c.error("a `{` that opens nothing")),
            (_, None) => {
                return Err(c.error(format!(
                    "expected `ROOT`{}, found `{w}`",
                    if joints.is_empty() {
                        ""
                    } else {
                        " or `MOTION`"
                    }
                )));
            }
            (_, Some(j)) => {
                return Err(c.error(format!(
                    "in `{}`: expected OFFSET, CHANNELS, JOINT, End Site or `}}`, found `{w}`",
                    joints[j].name
                )));
            }
        }
    }
    let frames = read_count(&mut c)?;
    let frame_time = read_frame_time(&mut c)?;
    if frames.saturating_mul(channels) > MAX_VALUES {
        return Err(c.error(format!(
            "{frames} frames of {channels} channels is more than the {MAX_VALUES} values inbetween reads"
        )));
    }
    if !c.rest.trim().is_empty() {
        return Err(c.error(format!(
            "unexpected `{}` after the frame time",
            c.rest.trim()
        )));
    }
    let values = read_frames(c, frames, channels)?;
    Ok(Bvh {
        joints,
        frame_time,
        values,
        channels,
    })
}

/// `n c1 .. cn` after CHANNELS: at most six, none twice.
fn read_channels(c: &mut Cursor) -> Result<Vec<Channel>> {
    let w = c.expect_word("the number of channels")?;
    let n: usize = w
        .parse()
        .ok()
        .filter(|&n| n <= 6)
        .ok_or_else(|| c.error(format!("CHANNELS: `{w}` is not a count of 0 to 6")))?;
    let mut list = Vec::with_capacity(n);
    for _ in 0..n {
        let w = c.expect_word("a channel name")?;
        let ch = Channel::named(w).ok_or_else(|| {
            c.error(format!(
                "`{w}` is not a channel (Xposition .. Zrotation); CHANNELS said {n}"
            ))
        })?;
        if list.contains(&ch) {
            return Err(c.error(format!("channel `{w}` is listed twice")));
        }
        list.push(ch);
    }
    Ok(list)
}

/// `Frames: n` (or `Frames:n`).
fn read_count(c: &mut Cursor) -> Result<usize> {
    let count = c.labelled("Frames", "the number of frames")?;
    let max = crate::formats::gltf::import::MAX_FRAMES as usize;
    count
        .parse::<usize>()
        .ok()
        .filter(|&n| n <= max)
        .ok_or_else(|| c.error(format!("Frames: `{count}` is not a count of 0 to {max}")))
}

/// `Frame Time: t`, a positive number of seconds.
fn read_frame_time(c: &mut Cursor) -> Result<f64> {
    c.keyword("Frame")?;
    let t = c.labelled("Time", "the frame time")?;
    number(t).filter(|&t| t > 0.0).ok_or_else(|| {
        c.error(format!(
            "Frame Time: `{t}` is not a positive number of seconds"
        ))
    })
}

/// `frames` lines of `channels` values each; blank lines are skipped, and
/// so is anything after the last frame.
fn read_frames(c: Cursor, frames: usize, channels: usize) -> Result<Vec<f64>> {
    let mut values = Vec::with_capacity((frames * channels).min(1 << 20));
    if channels == 0 {
        return Ok(values);
    }
    let mut last_line = c.line;
    let mut read = 0;
    for (line, text) in c.remaining_lines() {
        if read == frames {
            break;
        }
        last_line = line;
        let before = values.len();
        for w in text.split_ascii_whitespace() {
            let v = number(w).ok_or_else(|| ParseError {
                line,
                detail: format!(
                    "value {} of frame {read}: `{w}` is not a number of at most 1e9 in size",
                    values.len() - before + 1
                ),
            })?;
            values.push(v);
            if values.len() - before > channels {
                break;
            }
        }
        match values.len() - before {
            0 => continue,
            n if n > channels => {
                return Err(ParseError {
                    line,
                    detail: format!(
                        "frame {read} has more than {channels} values; the HIERARCHY has {channels} channels"
                    ),
                });
            }
            n if n < channels => {
                return Err(ParseError {
                    line,
                    detail: format!(
                        "frame {read} has {n} values; the HIERARCHY has {channels} channels"
                    ),
                });
            }
            _ => read += 1,
        }
    }
    if read < frames {
        return Err(ParseError {
            line: last_line.max(1),
            detail: format!("the file ends after {read} of its {frames} frames"),
        });
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str = "HIERARCHY\nROOT hips\n{\n  OFFSET 1 2 3\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT left leg\n  {\n    OFFSET 0 -1 0\n    CHANNELS 3 Xrotation Yrotation Zrotation\n    End Site\n    {\n      OFFSET 0 -1.5 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n1 2 3 4 5 6 7 8 9\n\n-1 -2 -3 -4 -5 -6 -7 -8 -9\n";

    fn error_of(text: &str) -> ParseError {
        parse(text).expect_err("an error")
    }

    #[test]
    fn a_two_joint_file_reads_as_written() {
        let b = parse(TWO).unwrap();
        assert_eq!(b.joints.len(), 2);
        let (hips, leg) = (&b.joints[0], &b.joints[1]);
        assert_eq!((hips.name.as_str(), hips.parent), ("hips", None));
        assert_eq!(hips.offset, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(
            hips.channels,
            [
                Channel::Position(0),
                Channel::Position(1),
                Channel::Position(2),
                Channel::Rotation(2),
                Channel::Rotation(0),
                Channel::Rotation(1)
            ]
        );
        assert_eq!((hips.first, hips.line), (0, 2));
        assert!(hips.ends.is_empty());
        assert_eq!((leg.name.as_str(), leg.parent), ("left leg", Some(0)));
        assert_eq!((leg.first, leg.line), (6, 6));
        assert_eq!(leg.ends, [DVec3::new(0.0, -1.5, 0.0)]);
        assert_eq!((b.frames(), b.channels, b.frame_time), (2, 9, 0.5));
        assert_eq!(b.frame(1)[0], -1.0);
        assert_eq!(b.frame(1)[8], -9.0);
    }

    #[test]
    fn crlf_tabs_braces_on_the_name_line_and_two_roots_read() {
        let text = "\u{feff}hierarchy\r\nROOT a {\r\n\tOFFSET 0 0 0\r\n\tCHANNELS 1 Zrotation\r\n}\r\nROOT b\r\n{\r\n OFFSET 0 0 0\r\n CHANNELS 0\r\n}\r\nMOTION\r\nFrames:1\r\nFrame Time:\t0.01\r\n7\r\n";
        let b = parse(text).unwrap();
        assert_eq!(b.joints[0].name, "a");
        assert_eq!((b.joints[1].name.as_str(), b.joints[1].parent), ("b", None));
        assert_eq!(b.joints[1].first, 1);
        assert_eq!((b.frames(), b.values.as_slice()), (1, &[7.0][..]));
    }

    #[test]
    fn a_file_without_channels_has_no_values_to_read() {
        let b = parse("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 5\nFrame Time: 1\n")
            .unwrap();
        assert_eq!((b.channels, b.frames(), b.values.len()), (0, 0, 0));
    }

    #[test]
    fn short_long_and_bad_motion_lines_name_their_line() {
        let short = TWO.replace("7 8 9\n\n", "7 8\n\n");
        assert_eq!(
            error_of(&short),
            ParseError {
                line: 19,
                detail: "frame 0 has 8 values; the HIERARCHY has 9 channels".into()
            }
        );
        let long = TWO.replace("-9\n", "-9 10 11\n");
        assert_eq!(
            error_of(&long),
            ParseError {
                line: 21,
                detail: "frame 1 has more than 9 values; the HIERARCHY has 9 channels".into()
            }
        );
        for bad in ["nan", "inf", "1e999", "1.1e9", "x"] {
            let e = error_of(&TWO.replace("-5 ", &format!("{bad} ")));
            assert_eq!(e.line, 21, "{bad}");
            assert_eq!(
                e.detail,
                format!("value 5 of frame 1: `{bad}` is not a number of at most 1e9 in size")
            );
        }
        let cut = TWO.replace("-1 -2 -3 -4 -5 -6 -7 -8 -9\n", "");
        assert_eq!(
            error_of(&cut),
            ParseError {
                line: 20,
                detail: "the file ends after 1 of its 2 frames".into()
            }
        );
        // What follows the last frame is not read.
        assert!(parse(&format!("{TWO}junk\n")).is_ok());
    }

    #[test]
    fn a_broken_hierarchy_names_its_line() {
        let cases: [(&str, &str, usize, &str); 13] = [
            (
                "HIERARCHY\n",
                "HIERARCHIES\n",
                1,
                "expected `HIERARCHY`, found `HIERARCHIES`",
            ),
            (
                "CHANNELS 3 X",
                "CHANNELS 7 X",
                9,
                "CHANNELS: `7` is not a count of 0 to 6",
            ),
            (
                "CHANNELS 3 X",
                "CHANNELS -1 X",
                9,
                "CHANNELS: `-1` is not a count of 0 to 6",
            ),
            (
                "Xrotation Yrotation Zrotation",
                "Xrotation Xrotation Zrotation",
                9,
                "channel `Xrotation` is listed twice",
            ),
            (
                "Xrotation Yrotation Zrotation",
                "Xrotation Wrotation Zrotation",
                9,
                "`Wrotation` is not a channel (Xposition .. Zrotation); CHANNELS said 3",
            ),
            (
                "OFFSET 0 -1 0",
                "OFFSET 0 nan 0",
                8,
                "OFFSET y: `nan` is not a number of at most 1e9 in size",
            ),
            ("JOINT left leg", "JOINT", 6, "JOINT has no name"),
            (
                "JOINT left leg",
                "BONE left leg",
                6,
                "in `hips`: expected OFFSET, CHANNELS, JOINT, End Site or `}`, found `BONE`",
            ),
            (
                "Frames: 2",
                "Frames: many",
                17,
                "Frames: `many` is not a count of 0 to 1000000",
            ),
            (
                "Frames: 2",
                "Frame: 2",
                17,
                "expected `Frames:`, found `Frame:`",
            ),
            (
                "Frame Time: 0.5",
                "Frame Time: 0",
                18,
                "Frame Time: `0` is not a positive number of seconds",
            ),
            (
                "Frame Time: 0.5",
                "Frame Time: 0.5 0.5",
                18,
                "unexpected `0.5` after the frame time",
            ),
            (
                "Frame Time: 0.5",
                "Frame Tyme: 0.5",
                18,
                "expected `Time:`, found `Tyme:`",
            ),
        ];
        for (from, to, line, detail) in cases {
            let text = TWO.replacen(from, to, 1);
            assert_eq!(
                error_of(&text),
                ParseError {
                    line,
                    detail: detail.into()
                },
                "{to}"
            );
        }
        assert_eq!(
            error_of("HIERARCHY\nMOTION\n").detail,
            "expected `ROOT`, found `MOTION`"
        );
        assert_eq!(
            error_of("HIERARCHY\nROOT a\n{\n").detail,
            "the file ends where `}` was expected"
        );
        assert_eq!(
            error_of(&TWO.replace("}\nMOTION", "}\n}\nMOTION")).detail,
            "expected `ROOT` or `MOTION`, found `}`"
        );
        assert_eq!(
            error_of(&TWO.replace("JOINT left leg\n  {", "JOINT left leg\n  {\n{")).detail,
            "a `{` that opens nothing"
        );
        let twice = TWO.replace(
            "CHANNELS 3 Xrotation Yrotation Zrotation",
            "CHANNELS 1 Xrotation\nCHANNELS 1 Yrotation",
        );
        assert_eq!(error_of(&twice).detail, "`left leg` has a second CHANNELS");
    }

    #[test]
    fn a_million_nested_joints_are_refused_without_recursion() {
        let mut text = String::from("HIERARCHY\nROOT r\n{\n");
        for i in 0..MAX_JOINTS {
            text.push_str(&format!("JOINT j{i}\n{{\n"));
        }
        let e = error_of(&text);
        assert_eq!(e.line, 2 + 2 * MAX_JOINTS);
        assert!(
            e.detail.starts_with("more than 65535 joints"),
            "{}",
            e.detail
        );
    }

    #[test]
    fn more_values_than_kept_are_refused_before_reading_them() {
        let mut text = String::from("HIERARCHY\n");
        for i in 0..17 {
            text.push_str(&format!(
                "ROOT r{i}\n{{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n}}\n"
            ));
        }
        text.push_str("MOTION\nFrames: 1000000\nFrame Time: 1\n");
        assert_eq!(
            error_of(&text).detail,
            "1000000 frames of 102 channels is more than the 100000000 values inbetween reads"
        );
        // Exactly the most: read (and here cut short).
        let exact = text.replacen(
            "CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation",
            "CHANNELS 4 Xposition Yposition Zposition Xrotation",
            1,
        );
        assert_eq!(
            error_of(&exact).detail,
            "the file ends after 0 of its 1000000 frames"
        );
    }
}
