//! One colour per controller and one line style per plant, for every
//! figure of every report.
//!
//! Figures used to pick colours by position ("the second controller of this
//! figure is orange"), so DLQR was orange in one figure and green in the
//! next. Here a series' look is a pure function of *what it shows*: the
//! controller key picks the colour ([`controller_color`]), the plant key
//! picks the stroke ([`plant_dash`]), and [`style`] combines both. Keys are
//! matched case-insensitively after trimming, so `"LQR"` and `"lqr"` agree.
//!
//! | controller key        | colour (Okabe–Ito)  |
//! |-----------------------|---------------------|
//! | `pid`                 | blue `#0072B2`      |
//! | `lqr`                 | vermillion `#D55E00`|
//! | `lqr-injection`, `lqr-inj` | bluish green `#009E73` |
//! | `dlqr`                | reddish purple `#CC79A7` |
//! | `lqi`                 | sky blue `#56B4E9`  |
//! | anything else         | orange, black or yellow, chosen by a stable hash of the key |
//!
//! | plant key   | stroke  |
//! |-------------|---------|
//! | `linear`, `lin` | solid |
//! | `nonlinear`, `nonlin` | dashed |
//! | anything else | dotted |
//!
//! Reference lines are grey ([`REFERENCE`]) with a fine dash, so they never
//! look like a controller.

use serde::{Deserialize, Serialize};

use crate::plot::LineStyle;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    /// `#RRGGBB`, as written into SVG, CSS and the HTML figure data.
    pub fn hex(self) -> String {
        format!("#{:02X}{:02X}{:02X}", self.0, self.1, self.2)
    }
}

/// A palette index (taken modulo [`PALETTE`]'s length), for series that
/// are not a controller, e.g. Monte Carlo samples.
impl From<usize> for Color {
    fn from(index: usize) -> Self {
        PALETTE[index % PALETTE.len()]
    }
}

/// Okabe–Ito palette (Okabe & Ito 2008, "Color Universal Design"), ordered
/// for lines on white: blue, vermillion, bluish green, reddish purple, sky
/// blue, orange, black, yellow. The first five are the controllers above.
pub const PALETTE: [Color; 8] = [
    Color(0x00, 0x72, 0xB2),
    Color(0xD5, 0x5E, 0x00),
    Color(0x00, 0x9E, 0x73),
    Color(0xCC, 0x79, 0xA7),
    Color(0x56, 0xB4, 0xE9),
    Color(0xE6, 0x9F, 0x00),
    Color(0x00, 0x00, 0x00),
    Color(0xF0, 0xE4, 0x42),
];

/// The English names of [`PALETTE`]'s colours, in its order.
const NAMES: [&str; 8] = [
    "blue",
    "vermillion",
    "bluish green",
    "reddish purple",
    "sky blue",
    "orange",
    "black",
    "yellow",
];

/// The name of a palette colour (for captions that describe a figure's
/// colours, so the words follow the palette); `None` for other colours.
pub fn color_name(color: Color) -> Option<&'static str> {
    PALETTE.iter().position(|c| *c == color).map(|i| NAMES[i])
}

/// Grey of reference lines (set-points, limits).
pub const REFERENCE: Color = Color(0x66, 0x66, 0x66);

/// Colour and stroke of one series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Style {
    /// Line colour.
    pub color: Color,
    /// Stroke pattern.
    pub dash: LineStyle,
}

fn key(s: &str) -> String {
    s.trim().to_ascii_lowercase().replace(['_', ' '], "-")
}

/// The colour of a controller (see the module table).
pub fn controller_color(controller: &str) -> Color {
    match key(controller).as_str() {
        "pid" => PALETTE[0],
        "lqr" => PALETTE[1],
        "lqr-injection" | "lqr-inj" => PALETTE[2],
        "dlqr" => PALETTE[3],
        "lqi" => PALETTE[4],
        other => {
            // FNV-1a: stable across runs and platforms, unlike std's hasher.
            let h = other.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
            });
            PALETTE[5 + (h % 3) as usize]
        }
    }
}

/// The stroke of a plant (see the module table).
pub fn plant_dash(plant: &str) -> LineStyle {
    match key(plant).as_str() {
        "linear" | "lin" => LineStyle::Solid,
        "nonlinear" | "nonlin" => LineStyle::Dashed,
        _ => LineStyle::Dotted,
    }
}

/// The look of a series showing `controller` flying `plant`.
pub fn style(controller: &str, plant: &str) -> Style {
    Style {
        color: controller_color(controller),
        dash: plant_dash(plant),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controllers_have_fixed_distinct_colours() {
        let keys = ["pid", "lqr", "lqr-injection", "dlqr", "lqi"];
        let colours: Vec<Color> = keys.iter().map(|k| controller_color(k)).collect();
        for (i, a) in colours.iter().enumerate() {
            for b in &colours[i + 1..] {
                assert_ne!(a, b);
            }
        }
        assert_eq!(controller_color("DLQR"), controller_color(" dlqr "));
        assert_eq!(controller_color("lqr_injection"), colours[2]);
        assert_eq!(controller_color("lqr-inj"), colours[2]);
        // Unknown keys are stable and never take a known controller's colour.
        let other = controller_color("mpc");
        assert_eq!(other, controller_color("MPC"));
        assert!(!colours.contains(&other));
    }

    #[test]
    fn plants_have_fixed_strokes() {
        assert_eq!(plant_dash("linear"), LineStyle::Solid);
        assert_eq!(plant_dash("Nonlinear"), LineStyle::Dashed);
        assert_eq!(plant_dash("hardware"), LineStyle::Dotted);
        let s = style("pid", "nonlinear");
        assert_eq!((s.color, s.dash), (PALETTE[0], LineStyle::Dashed));
        assert_eq!(Color(0, 0x72, 0xB2).hex(), "#0072B2");
        assert_eq!(Color::from(9), PALETTE[1]);
        assert_eq!(color_name(controller_color("dlqr")), Some("reddish purple"));
        assert_eq!(color_name(REFERENCE), None);
    }
}
