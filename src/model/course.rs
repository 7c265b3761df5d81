//! Closed-loop tracks: the ISO 3888 lane changes set out in cones, and the reference
//! line a driver follows through them (or a straight line or a circle, for tests).
//!
//! Axes are the ground frame of the state: X forward along the approach, Y to the left,
//! the vehicle's CG at the origin heading along X at t = 0. Gate 1 starts
//! [`ENTRY_X_M`] ahead. Gate dimensions, with W the vehicle's body width (left-first
//! tracks; a right-first track is the mirror image, Y → −Y):
//!
//! | standard | gate 1 | gap | gate 2 | gap | gate 3 |
//! |---|---|---|---|---|---|
//! | ISO 3888-1 | 15 m, 1.1 W + 0.25 | 30 m | 25 m, 1.2 W + 0.25, its right edge 3.5 m left of gate 1's centre line | 25 m | 15 m, 1.3 W + 0.25, right edges of gates 1 and 3 aligned |
//! | ISO 3888-2 | 12 m, 1.1 W + 0.25 | 13.5 m | 11 m, W + 1, its right edge 1 m left of gate 1's left edge | 12.5 m | 12 m, 3 m, right edges of gates 1 and 3 aligned |
//!
//! The reference line runs through the gate centres: straight inside each gate, and
//! across each gap the quintic smoothstep s(ξ) = 10ξ³ − 15ξ⁴ + 6ξ⁵ (ξ from 0 at one gate's
//! exit to 1 at the next gate's entry), so its slope and curvature are continuous.

/// Distance from the vehicle's starting CG position to gate 1's entry (m).
pub const ENTRY_X_M: f64 = 10.0;

/// The two ISO 3888 tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Standard {
    /// ISO 3888-1: the double lane change.
    Iso3888_1,
    /// ISO 3888-2: the obstacle avoidance ("moose") test.
    Iso3888_2,
}

impl Standard {
    /// Both, in order.
    pub const ALL: [Standard; 2] = [Standard::Iso3888_1, Standard::Iso3888_2];

    /// Name as a manoeuvre kind (`iso3888_1`, `iso3888_2`).
    pub fn name(self) -> &'static str {
        match self {
            Standard::Iso3888_1 => "iso3888_1",
            Standard::Iso3888_2 => "iso3888_2",
        }
    }

    /// The title of its chart ("ISO 3888-2").
    pub fn title(self) -> &'static str {
        match self {
            Standard::Iso3888_1 => "ISO 3888-1",
            Standard::Iso3888_2 => "ISO 3888-2",
        }
    }

    /// Parses `iso3888-1`, `iso3888_1`, `3888-1` and the like.
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.trim().to_ascii_lowercase().replace('-', "_");
        Self::ALL.into_iter().find(|k| k.name() == s || k.name().strip_prefix("iso") == Some(s.as_str()))
    }
}

impl crate::model::quantity::Choice for Standard {
    const ALL: &'static [Self] = &Standard::ALL;
    fn name(self) -> &'static str {
        Standard::name(self)
    }
    fn doc(self) -> &'static str {
        match self {
            Standard::Iso3888_1 => "ISO 3888-1, the double lane change.",
            Standard::Iso3888_2 => "ISO 3888-2, the obstacle avoidance (\"moose\") test.",
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            Standard::Iso3888_1 => &["iso3888-1"],
            Standard::Iso3888_2 => &["iso3888-2"],
        }
    }
}

/// One gate: a lane between two rows of cones (m, ground axes).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Gate {
    /// Where it starts along X (m).
    pub x_start_m: f64,
    /// Where it ends along X (m).
    pub x_end_m: f64,
    /// Its right boundary (m).
    pub y_right_m: f64,
    /// Its left boundary (m).
    pub y_left_m: f64,
}

impl Gate {
    /// Lateral position of its centre line (m).
    pub fn centre_m(&self) -> f64 {
        0.5 * (self.y_left_m + self.y_right_m)
    }

    /// Its width (m).
    pub fn width_m(&self) -> f64 {
        self.y_left_m - self.y_right_m
    }

    /// Its length (m).
    pub fn length_m(&self) -> f64 {
        self.x_end_m - self.x_start_m
    }

    fn mirrored(self) -> Gate {
        Gate { y_right_m: -self.y_left_m, y_left_m: -self.y_right_m, ..self }
    }
}

/// An ISO 3888 track for a vehicle of a given width.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Course {
    /// Which track.
    pub standard: Standard,
    /// Gates 1, 2, 3.
    pub gates: [Gate; 3],
}

/// The quintic smoothstep and its derivative on ξ ∈ [0, 1].
fn smoothstep(xi: f64) -> (f64, f64) {
    let xi = xi.clamp(0.0, 1.0);
    let s = xi * xi * xi * (10.0 + xi * (-15.0 + 6.0 * xi));
    let ds = 30.0 * xi * xi * (1.0 - xi) * (1.0 - xi);
    (s, ds)
}

impl Course {
    /// The track of `standard` for a body `width_m` wide, first lane change to the left
    /// (or to the right, the mirror image).
    pub fn new(standard: Standard, width_m: f64, left_first: bool) -> Self {
        let w = width_m;
        // (length, width, right edge) of each gate, and the two gaps.
        let (g1, gap1, g2, gap2, g3) = match standard {
            Standard::Iso3888_1 => {
                let a = 1.1 * w + 0.25;
                (
                    (15.0, a, -a / 2.0),
                    30.0,
                    (25.0, 1.2 * w + 0.25, 3.5),
                    25.0,
                    (15.0, 1.3 * w + 0.25, -a / 2.0),
                )
            }
            Standard::Iso3888_2 => {
                let a = 1.1 * w + 0.25;
                ((12.0, a, -a / 2.0), 13.5, (11.0, w + 1.0, a / 2.0 + 1.0), 12.5, (12.0, 3.0, -a / 2.0))
            }
        };
        let gate = |x0: f64, (len, width, right): (f64, f64, f64)| Gate {
            x_start_m: x0,
            x_end_m: x0 + len,
            y_right_m: right,
            y_left_m: right + width,
        };
        let first = gate(ENTRY_X_M, g1);
        let second = gate(first.x_end_m + gap1, g2);
        let third = gate(second.x_end_m + gap2, g3);
        let gates = [first, second, third];
        Self { standard, gates: if left_first { gates } else { gates.map(Gate::mirrored) } }
    }

    /// Where the last gate ends (m).
    pub fn end_x_m(&self) -> f64 {
        self.gates[2].x_end_m
    }

    /// The reference line's lateral position (m) and slope dY/dX at `x_m`.
    pub fn reference(&self, x_m: f64) -> (f64, f64) {
        let g = &self.gates;
        for k in 0..2 {
            let (from, to) = (g[k], g[k + 1]);
            if x_m < from.x_end_m {
                return (from.centre_m(), 0.0);
            }
            if x_m < to.x_start_m {
                let gap = to.x_start_m - from.x_end_m;
                let (s, ds) = smoothstep((x_m - from.x_end_m) / gap);
                let dy = to.centre_m() - from.centre_m();
                return (from.centre_m() + dy * s, dy * ds / gap);
            }
        }
        (g[2].centre_m(), 0.0)
    }
}

/// What a driver steers along.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Route {
    /// The centre line of an ISO 3888 track.
    Track(Course),
    /// The line Y = `offset_m` (a straight road the car starts beside).
    Straight {
        /// Lateral position of the line (m).
        offset_m: f64,
    },
    /// A circle through the origin, tangent to X there, curving left (`radius_m` > 0)
    /// or right (< 0).
    Circle {
        /// Signed radius (m).
        radius_m: f64,
    },
}

impl Route {
    /// How far the route lies to the left of the point (x, y) (m), measured across it:
    /// the driver's preview error at that point.
    pub fn lateral_error_m(&self, x_m: f64, y_m: f64) -> f64 {
        self.lateral_error_with_gradient(x_m, y_m).0
    }

    /// [`Route::lateral_error_m`] and its gradient (∂e/∂x, ∂e/∂y). A circle's centre is
    /// at (0, R): a left circle lies to the left of points outside it.
    pub fn lateral_error_with_gradient(&self, x_m: f64, y_m: f64) -> (f64, f64, f64) {
        match *self {
            Route::Track(course) => {
                let (y_ref, slope) = course.reference(x_m);
                (y_ref - y_m, slope, -1.0)
            }
            Route::Straight { offset_m } => (offset_m - y_m, 0.0, -1.0),
            Route::Circle { radius_m } => {
                let (dx, dy) = (x_m, y_m - radius_m);
                let d = (dx * dx + dy * dy).sqrt();
                let sign = radius_m.signum();
                ((d - radius_m.abs()) * sign, sign * dx / d, sign * dy / d)
            }
        }
    }

    /// The same route mirrored about the X axis.
    pub fn mirrored(&self) -> Route {
        match *self {
            Route::Track(c) => Route::Track(Course { gates: c.gates.map(Gate::mirrored), ..c }),
            Route::Straight { offset_m } => Route::Straight { offset_m: -offset_m },
            Route::Circle { radius_m } => Route::Circle { radius_m: -radius_m },
        }
    }
}

/// What a closed-loop run follows, before the vehicle's width is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// An ISO 3888 track, its first lane change to the left or the right.
    Track {
        /// Which track.
        standard: Standard,
        /// Whether the first lane change is to the left.
        left_first: bool,
    },
    /// A straight line at `offset_m` to the left.
    Straight {
        /// Lateral position of the line (m).
        offset_m: f64,
    },
    /// A circle through the origin, left for `radius_m` > 0.
    Circle {
        /// Signed radius (m).
        radius_m: f64,
    },
}

impl Target {
    /// The route for a body `width_m` wide.
    pub fn route(&self, width_m: f64) -> Route {
        match *self {
            Target::Track { standard, left_first } => {
                Route::Track(Course::new(standard, width_m, left_first))
            }
            Target::Straight { offset_m } => Route::Straight { offset_m },
            Target::Circle { radius_m } => Route::Circle { radius_m },
        }
    }

    /// The mirror image (Y → −Y).
    pub fn mirrored(&self) -> Target {
        match *self {
            Target::Track { standard, left_first } => Target::Track { standard, left_first: !left_first },
            Target::Straight { offset_m } => Target::Straight { offset_m: -offset_m },
            Target::Circle { radius_m } => Target::Circle { radius_m: -radius_m },
        }
    }

    /// Its kind's name: the standard's, `straight_line` or `circle`.
    pub fn name(&self) -> &'static str {
        match self {
            Target::Track { standard, .. } => standard.name(),
            Target::Straight { .. } => "straight_line",
            Target::Circle { .. } => "circle",
        }
    }

    /// Every number that defines it (for run hashes).
    pub fn numbers(&self) -> [f64; 3] {
        match *self {
            Target::Track { standard, left_first } => {
                [0.0, standard as u8 as f64, if left_first { 1.0 } else { -1.0 }]
            }
            Target::Straight { offset_m } => [1.0, offset_m, 0.0],
            Target::Circle { radius_m } => [2.0, radius_m, 0.0],
        }
    }
}

/// The ground-frame corners of a body outline: `front_m` ahead of and `rear_m` behind
/// the CG, `half_width_m` either side, at (x, y) heading ψ. Order: front left, front
/// right, rear left, rear right. (The outline ignores body roll: a roll of 5° moves a
/// 1.4 m high roof corner 0.12 m, which a cone at the ground does not see.)
pub fn body_corners(
    x_m: f64,
    y_m: f64,
    psi_rad: f64,
    front_m: f64,
    rear_m: f64,
    half_width_m: f64,
) -> [(f64, f64); 4] {
    let (s, c) = super::lanes::sin_cos1(psi_rad);
    let at = |dx: f64, dy: f64| (x_m + c * dx - s * dy, y_m + s * dx + c * dy);
    [
        at(front_m, half_width_m),
        at(front_m, -half_width_m),
        at(-rear_m, half_width_m),
        at(-rear_m, -half_width_m),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn gates_follow_the_standards_for_two_widths() {
        for w in [1.6, 1.844] {
            let c = Course::new(Standard::Iso3888_2, w, true);
            let [g1, g2, g3] = c.gates;
            let a = 1.1 * w + 0.25;
            assert_relative_eq!(g1.length_m(), 12.0);
            assert_relative_eq!(g1.width_m(), a, max_relative = 1e-12);
            assert_relative_eq!(g1.centre_m(), 0.0, epsilon = 1e-12);
            assert_relative_eq!(g2.x_start_m - g1.x_end_m, 13.5);
            assert_relative_eq!(g2.length_m(), 11.0);
            assert_relative_eq!(g2.width_m(), w + 1.0, max_relative = 1e-12);
            assert_relative_eq!(g2.y_right_m - g1.y_left_m, 1.0, max_relative = 1e-12);
            assert_relative_eq!(g3.x_start_m - g2.x_end_m, 12.5);
            assert_relative_eq!(g3.length_m(), 12.0);
            assert_relative_eq!(g3.width_m(), 3.0, max_relative = 1e-12);
            assert_relative_eq!(g3.y_right_m, g1.y_right_m);
            assert_relative_eq!(g3.x_end_m - g1.x_start_m, 61.0);

            let c = Course::new(Standard::Iso3888_1, w, true);
            let [g1, g2, g3] = c.gates;
            assert_relative_eq!(g1.length_m(), 15.0);
            assert_relative_eq!(g1.width_m(), a, max_relative = 1e-12);
            assert_relative_eq!(g2.x_start_m - g1.x_end_m, 30.0);
            assert_relative_eq!(g2.length_m(), 25.0);
            assert_relative_eq!(g2.width_m(), 1.2 * w + 0.25, max_relative = 1e-12);
            assert_relative_eq!(g2.y_right_m, 3.5);
            assert_relative_eq!(g3.x_start_m - g2.x_end_m, 25.0);
            assert_relative_eq!(g3.length_m(), 15.0);
            assert_relative_eq!(g3.width_m(), 1.3 * w + 0.25, max_relative = 1e-12);
            assert_relative_eq!(g3.y_right_m, g1.y_right_m);
            assert_relative_eq!(g3.x_end_m - g1.x_start_m, 110.0);
        }
    }

    #[test]
    fn the_reference_line_is_smooth_through_the_gate_centres() {
        let c = Course::new(Standard::Iso3888_2, 1.8, true);
        for g in c.gates {
            for x in [g.x_start_m, 0.5 * (g.x_start_m + g.x_end_m), g.x_end_m - 1e-9] {
                assert_relative_eq!(c.reference(x).0, g.centre_m(), epsilon = 1e-9);
            }
        }
        // Continuous slope: compare the analytic slope with differences, everywhere.
        let mut x = 0.0;
        while x < c.end_x_m() + 5.0 {
            let h = 1e-5;
            let fd = (c.reference(x + h).0 - c.reference(x - h).0) / (2.0 * h);
            assert_relative_eq!(c.reference(x).1, fd, epsilon = 1e-6);
            x += 0.37;
        }
    }

    #[test]
    fn right_first_tracks_mirror_left_first_ones() {
        for s in Standard::ALL {
            let l = Course::new(s, 1.7, true);
            let r = Course::new(s, 1.7, false);
            assert_eq!(Route::Track(l).mirrored(), Route::Track(r));
            for x in [12.0, 30.0, 47.0] {
                assert_eq!(l.reference(x).0, -r.reference(x).0);
            }
        }
    }

    #[test]
    fn lateral_error_points_toward_the_route() {
        assert_eq!(Route::Straight { offset_m: 1.0 }.lateral_error_m(3.0, 0.25), 0.75);
        let left = Route::Circle { radius_m: 50.0 };
        assert!(left.lateral_error_m(10.0, 0.0) > 0.0, "outside a left circle: steer left");
        assert_relative_eq!(left.lateral_error_m(50.0, 50.0), 0.0, epsilon = 1e-12);
        assert_eq!(left.mirrored().lateral_error_m(10.0, 0.0), -left.lateral_error_m(10.0, 0.0));
    }

    #[test]
    fn corners_turn_with_the_heading() {
        let c = body_corners(1.0, 2.0, std::f64::consts::FRAC_PI_2, 3.0, 1.0, 0.5);
        assert_relative_eq!(c[0].0, 0.5, epsilon = 1e-12); // front left: ahead is +Y, left is −X
        assert_relative_eq!(c[0].1, 5.0, epsilon = 1e-12);
        assert_relative_eq!(c[3].0, 1.5, epsilon = 1e-12);
        assert_relative_eq!(c[3].1, 1.0, epsilon = 1e-12);
        assert_eq!(Standard::parse("iso3888-2"), Some(Standard::Iso3888_2));
        assert_eq!(Standard::parse("3888-1"), Some(Standard::Iso3888_1));
    }
}
