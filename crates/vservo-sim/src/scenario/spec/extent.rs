//! `[camera] width` and `height`: a pixel count, or `"unbounded"` for
//! studies that must not stop when a feature leaves the sensor.

use serde::{Deserialize, Deserializer, Serialize, Serializer, de};
use std::fmt;

/// One dimension of the image: `width = 640` (px) or
/// `width = "unbounded"`.
///
/// An unbounded image has no border: no feature ever leaves it (a point
/// behind the camera is still lost), the initial-view check and a sweep's
/// invalid starts only test that every point projects, and lines are
/// measured over a 2×2 square of normalised coordinates around their foot
/// point. A rendered frame (`[image]`) needs a finite size, so `check`
/// refuses the two together. Both dimensions are bounded or both are
/// unbounded (`height` may then be left out).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageExtent {
    /// A finite number of pixels.
    Pixels(u32),
    /// No border.
    Unbounded,
}

impl ImageExtent {
    /// The pixel count, `None` when unbounded.
    pub fn pixels(self) -> Option<u32> {
        match self {
            ImageExtent::Pixels(n) => Some(n),
            ImageExtent::Unbounded => None,
        }
    }
}

impl fmt::Display for ImageExtent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImageExtent::Pixels(n) => write!(f, "{n}"),
            ImageExtent::Unbounded => f.write_str("unbounded"),
        }
    }
}

impl Serialize for ImageExtent {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            ImageExtent::Pixels(n) => s.serialize_u32(*n),
            ImageExtent::Unbounded => s.serialize_str("unbounded"),
        }
    }
}

impl<'de> Deserialize<'de> for ImageExtent {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl de::Visitor<'_> for V {
            type Value = ImageExtent;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number of pixels or \"unbounded\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ImageExtent, E> {
                u32::try_from(v)
                    .map(ImageExtent::Pixels)
                    .map_err(|_| E::custom(format!("{v} is not a number of pixels (0 ..= {})", u32::MAX)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ImageExtent, E> {
                u32::try_from(v)
                    .map(ImageExtent::Pixels)
                    .map_err(|_| E::custom(format!("{v} is not a number of pixels (0 ..= {})", u32::MAX)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ImageExtent, E> {
                match v {
                    "unbounded" => Ok(ImageExtent::Unbounded),
                    _ => Err(E::unknown_variant(v, &["unbounded", "a number of pixels"])),
                }
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize, Serialize)]
    struct T {
        w: ImageExtent,
    }

    #[test]
    fn reads_and_writes_both_forms() {
        let t: T = toml::from_str("w = 640").unwrap();
        assert_eq!(t.w, ImageExtent::Pixels(640));
        let t: T = toml::from_str("w = \"unbounded\"").unwrap();
        assert_eq!(t.w, ImageExtent::Unbounded);
        assert_eq!(toml::to_string(&t).unwrap().trim(), "w = \"unbounded\"");
        assert!(toml::from_str::<T>("w = -3").is_err());
        assert!(toml::from_str::<T>("w = \"infinite\"").is_err());
        assert!(toml::from_str::<T>("w = 1.5").is_err());
    }
}
