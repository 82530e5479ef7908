//! Trajectory files: recorded scalpel motion, the format the replay example,
//! the viewer and tests share.
//!
//! ```json
//! {"kind": "point", "strokes": [[[x, y], ...], ...]}
//! {"kind": "segment", "strokes": [[[hx, hy, hz, tx, ty, tz], ...], ...]}
//! {"kind": "segment", "scalpels": [[stroke, ...], [stroke, ...], ...]}
//! ```
//! A stroke is one continuous contact; the scalpel is lifted between strokes.
//! `point` samples are a point scalpel in the plane; `segment` samples are the
//! head and tail of a blade. Samples may start and end outside the mesh.
//!
//! **Several scalpels** moving at once (§5.3.2) are given by `"scalpels"`
//! instead of `"strokes"`: one list of strokes per scalpel. They share one
//! clock: each scalpel's samples and lifts (one after each of its strokes)
//! are numbered from 0, and step `k` of every scalpel happens in frame `k`,
//! in the order of the list ([`Trajectory::frames`]). A file with
//! `"strokes"` is the one-scalpel case. An empty stroke is a scalpel that
//! waits: its lift is a frame in which it does nothing (a scalpel that
//! appears later than the first).
//!
//! **A cut saved in the middle of a stroke** says which scalpels are still
//! in contact at its end with `"held": [scalpel, ...]` (indices in the list
//! of scalpels): their last stroke is not followed by a lift, so that
//! playing the file leaves their incisions open, to be continued
//! (`bevy_incision`'s plugin saves and restores a cut this way). Readers of
//! the older format ignore the field.
//!
//! Numbers are written in the shortest form that reads back as the same
//! `f64`, and read back exactly, so a trajectory survives a save bit for bit.

use glam::{DVec2, DVec3};
use serde_json::Value;
use std::path::Path;
use thiserror::Error;

/// The kind of scalpel a trajectory drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalpelKind {
    /// A point in the plane (§5.2).
    Point,
    /// A line segment from head to tail (§5.3).
    Segment,
}

/// One scalpel position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sample {
    /// A point scalpel.
    Point(DVec2),
    /// A line scalpel, head and tail.
    Segment {
        /// The head (the end held by the hand).
        head: DVec3,
        /// The tail (the tip that cuts).
        tail: DVec3,
    },
}

/// A recorded scalpel motion: strokes of samples, for one scalpel or
/// several moving at once.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The scalpel kind.
    pub kind: ScalpelKind,
    /// The (first) scalpel's strokes; the scalpel is lifted between them.
    pub strokes: Vec<Vec<Sample>>,
    /// The strokes of further scalpels moving at the same time (see the
    /// [module docs](self)); empty for one scalpel.
    pub others: Vec<Vec<Vec<Sample>>>,
    /// The scalpels (indices, the first one 0) still in contact at the end:
    /// their last stroke has no lift after it (see the [module docs](self)).
    /// Empty for a finished recording.
    pub held: Vec<usize>,
}

/// One step of one scalpel in a frame of [`Trajectory::frames`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// Move to the sample.
    Move(Sample),
    /// Lift the scalpel (its stroke ended).
    Lift,
}

/// What is wrong with a trajectory file.
#[derive(Debug, Error)]
pub enum TrajectoryError {
    /// The file cannot be read.
    #[error("cannot read the trajectory file: {0}")]
    Io(#[from] std::io::Error),
    /// The text is not JSON.
    #[error("not valid JSON at line {line}, column {column}: {message}")]
    Json {
        /// Line of the error (1-based).
        line: usize,
        /// Column of the error (1-based).
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// The JSON is not a trajectory.
    #[error("{0}; expected {{\"kind\": \"point\"|\"segment\", \"strokes\": [[sample, ...], ...]}}")]
    Shape(String),
    /// A sample is malformed.
    #[error("stroke {stroke}, sample {sample}: {message}")]
    Sample {
        /// Stroke index (0-based).
        stroke: usize,
        /// Sample index within the stroke (0-based).
        sample: usize,
        /// What is wrong.
        message: String,
    },
}

impl Trajectory {
    /// A point-scalpel trajectory.
    pub fn points(strokes: Vec<Vec<DVec2>>) -> Self {
        Self {
            kind: ScalpelKind::Point,
            strokes: strokes
                .into_iter()
                .map(|s| s.into_iter().map(Sample::Point).collect())
                .collect(),
            others: Vec::new(),
            held: Vec::new(),
        }
    }

    /// A blade trajectory: each sample is `(head, tip)`.
    pub fn blades(strokes: Vec<Vec<(DVec3, DVec3)>>) -> Self {
        Self::several_blades(vec![strokes])
    }

    /// A trajectory of several point scalpels moving at once: the strokes of
    /// each scalpel.
    pub fn several_points(scalpels: Vec<Vec<Vec<DVec2>>>) -> Self {
        let mut all = scalpels.into_iter().map(|strokes| {
            strokes
                .into_iter()
                .map(|s| s.into_iter().map(Sample::Point).collect())
                .collect()
        });
        let strokes = all.next().unwrap_or_default();
        Self {
            kind: ScalpelKind::Point,
            strokes,
            others: all.collect(),
            held: Vec::new(),
        }
    }

    /// A trajectory of several blades moving at once: the strokes of each
    /// scalpel, each sample `(head, tip)`.
    pub fn several_blades(scalpels: Vec<Vec<Vec<(DVec3, DVec3)>>>) -> Self {
        let mut all = scalpels.into_iter().map(|strokes| {
            strokes
                .into_iter()
                .map(|s| {
                    s.into_iter()
                        .map(|(head, tail)| Sample::Segment { head, tail })
                        .collect()
                })
                .collect()
        });
        Self {
            kind: ScalpelKind::Segment,
            strokes: all.next().unwrap_or_default(),
            others: all.collect(),
            held: Vec::new(),
        }
    }

    /// How many scalpels the trajectory moves.
    pub fn scalpel_count(&self) -> usize {
        1 + self.others.len()
    }

    /// The strokes of each scalpel, the first one first.
    pub fn scalpels(&self) -> impl Iterator<Item = &Vec<Vec<Sample>>> {
        std::iter::once(&self.strokes).chain(&self.others)
    }

    /// The trajectory frame by frame: in frame `k`, step `k` of every scalpel
    /// that has one, with the scalpel's index (each scalpel's steps are its
    /// samples with a lift after each stroke). For one scalpel this is its
    /// samples and lifts in order, one a frame. A [held](Trajectory::held)
    /// scalpel's last stroke has no lift.
    pub fn frames(&self) -> Vec<Vec<(usize, Step)>> {
        let steps: Vec<Vec<Step>> = self
            .scalpels()
            .enumerate()
            .map(|(i, strokes)| {
                let mut steps: Vec<Step> = strokes
                    .iter()
                    .flat_map(|s| s.iter().map(|&x| Step::Move(x)).chain([Step::Lift]))
                    .collect();
                if self.held.contains(&i) && !strokes.is_empty() {
                    steps.pop();
                }
                steps
            })
            .collect();
        let n = steps.iter().map(Vec::len).max().unwrap_or(0);
        (0..n)
            .map(|k| {
                steps
                    .iter()
                    .enumerate()
                    .filter_map(|(i, s)| s.get(k).map(|&x| (i, x)))
                    .collect()
            })
            .collect()
    }

    /// The point samples of each stroke as 3D polylines at z = 0 (segment
    /// samples give their tails, the cutting ends), for drawing the path.
    pub fn polylines(&self) -> Vec<Vec<DVec3>> {
        self.scalpels()
            .flatten()
            .map(|s| {
                s.iter()
                    .map(|x| match *x {
                        Sample::Point(p) => p.extend(0.0),
                        Sample::Segment { tail, .. } => tail,
                    })
                    .collect()
            })
            .collect()
    }

    /// Reads a trajectory file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, TrajectoryError> {
        Self::parse(&std::fs::read_to_string(path)?)
    }

    /// Parses trajectory JSON.
    pub fn parse(text: &str) -> Result<Self, TrajectoryError> {
        let v: Value = serde_json::from_str(text).map_err(|e| TrajectoryError::Json {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        let shape = |m: &str| TrajectoryError::Shape(m.to_string());
        let obj = v
            .as_object()
            .ok_or_else(|| shape("the top level is not an object"))?;
        let kind = match obj.get("kind").and_then(Value::as_str) {
            Some("point") => ScalpelKind::Point,
            Some("segment") => ScalpelKind::Segment,
            Some(other) => return Err(shape(&format!("unknown kind \"{other}\""))),
            None => return Err(shape("missing \"kind\"")),
        };
        let want = match kind {
            ScalpelKind::Point => 2,
            ScalpelKind::Segment => 6,
        };
        let lists: Vec<&Vec<Value>> = match (obj.get("strokes"), obj.get("scalpels")) {
            (Some(_), Some(_)) => {
                return Err(shape("both \"strokes\" and \"scalpels\"; give one"));
            }
            (Some(strokes), None) => vec![
                strokes
                    .as_array()
                    .ok_or_else(|| shape("\"strokes\" is not an array"))?,
            ],
            (None, Some(scalpels)) => {
                let scalpels = scalpels
                    .as_array()
                    .filter(|a| !a.is_empty())
                    .ok_or_else(|| shape("\"scalpels\" is not a non-empty array"))?;
                scalpels
                    .iter()
                    .enumerate()
                    .map(|(i, s)| {
                        s.as_array().ok_or_else(|| {
                            shape(&format!("scalpel {i} is not an array of strokes"))
                        })
                    })
                    .collect::<Result<_, _>>()?
            }
            (None, None) => return Err(shape("missing \"strokes\" array")),
        };
        let mut scalpels = Vec::with_capacity(lists.len());
        let mut first = 0;
        for strokes in lists {
            scalpels.push(Self::parse_strokes(strokes, kind, want, first)?);
            first += strokes.len();
        }
        let count = scalpels.len();
        let held = match obj.get("held") {
            None => Vec::new(),
            Some(h) => h
                .as_array()
                .and_then(|a| {
                    a.iter()
                        .map(|i| i.as_u64().map(|i| i as usize).filter(|&i| i < count))
                        .collect::<Option<Vec<usize>>>()
                })
                .ok_or_else(|| {
                    shape(&format!(
                        "\"held\" is not an array of scalpel indices below {count}"
                    ))
                })?,
        };
        let mut scalpels = scalpels.into_iter();
        Ok(Self {
            kind,
            strokes: scalpels.next().unwrap_or_default(),
            others: scalpels.collect(),
            held,
        })
    }

    /// The strokes of one scalpel; `first` numbers the first stroke in error
    /// messages (strokes are counted across scalpels).
    fn parse_strokes(
        strokes: &[Value],
        kind: ScalpelKind,
        want: usize,
        first: usize,
    ) -> Result<Vec<Vec<Sample>>, TrajectoryError> {
        let mut out = Vec::with_capacity(strokes.len());
        for (si, stroke) in strokes.iter().enumerate() {
            let si = first + si;
            let samples = stroke.as_array().ok_or_else(|| TrajectoryError::Sample {
                stroke: si,
                sample: 0,
                message: "the stroke is not an array of samples".into(),
            })?;
            let mut s = Vec::with_capacity(samples.len());
            for (k, sample) in samples.iter().enumerate() {
                let err = |message: String| TrajectoryError::Sample {
                    stroke: si,
                    sample: k,
                    message,
                };
                let nums = sample
                    .as_array()
                    .ok_or_else(|| err(format!("expected an array of {want} numbers")))?;
                if nums.len() != want {
                    return Err(err(format!(
                        "expected {want} numbers, found {}",
                        nums.len()
                    )));
                }
                let mut c = [0.0; 6];
                for (i, n) in nums.iter().enumerate() {
                    c[i] = n
                        .as_f64()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| err(format!("entry {i} is not a finite number")))?;
                }
                s.push(match kind {
                    ScalpelKind::Point => Sample::Point(DVec2::new(c[0], c[1])),
                    ScalpelKind::Segment => Sample::Segment {
                        head: DVec3::new(c[0], c[1], c[2]),
                        tail: DVec3::new(c[3], c[4], c[5]),
                    },
                });
            }
            out.push(s);
        }
        Ok(out)
    }

    /// The trajectory as JSON text (the format [`Trajectory::parse`] reads).
    pub fn to_json(&self) -> String {
        let strokes = |strokes: &Vec<Vec<Sample>>| -> Vec<Value> {
            strokes
                .iter()
                .map(|s| {
                    Value::Array(
                        s.iter()
                            .map(|x| match x {
                                Sample::Point(p) => serde_json::json!([p.x, p.y]),
                                Sample::Segment { head, tail } => serde_json::json!([
                                    head.x, head.y, head.z, tail.x, tail.y, tail.z
                                ]),
                            })
                            .collect(),
                    )
                })
                .collect()
        };
        let kind = match self.kind {
            ScalpelKind::Point => "point",
            ScalpelKind::Segment => "segment",
        };
        let mut out = if self.others.is_empty() {
            serde_json::json!({"kind": kind, "strokes": strokes(&self.strokes)})
        } else {
            let all: Vec<Vec<Value>> = self.scalpels().map(strokes).collect();
            serde_json::json!({"kind": kind, "scalpels": all})
        };
        if !self.held.is_empty() {
            out["held"] = serde_json::json!(self.held);
        }
        out.to_string()
    }
}
