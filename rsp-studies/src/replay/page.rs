//! The replay page: its data, computed here, and the HTML that carries it with three.js
//! and the viewer inlined.
//!
//! The data is one JSON object in a `<script type="application/json">` element
//! (`replay/page/viewer.js` reads it; `docs/replay.md` lists its fields). Number arrays
//! travel as base64 of little-endian `Float64Array`s (times, poses, torques: exactly the
//! run's values) or `Float32Array`s (the drawn geometry).

use nalgebra::{Rotation3, UnitQuaternion};
use rsp_runtime::Vec3;

use super::{Frame, Meta, ReplayError};
use rsp_model::numeric;
use rsp_model::params::ModelParams;

/// The page, with `{{title}}`, `{{data}}`, `{{three}}` and `{{viewer}}` to fill in.
const TEMPLATE: &str = include_str!("../../../replay/page/replay.html");
/// The viewer: places what the data holds and plays it.
const VIEWER: &str = include_str!("../../../replay/page/viewer.js");
/// three.js, bundled and minified from its pinned npm package with its licence at the top
/// (`replay/build.mjs`; checked for drift by `scripts/setup-replay.sh`).
const THREE: &str = include_str!("../../../replay/dist/three.min.js");

/// The data layout's version (the viewer checks it).
const DATA_VERSION: u32 = 1;

/// Per frame, the `Float64` scalars: `t` [s], `x` [rad] ×3, `x_d` [rad] ×3, `|e_x|`
/// [rad], `tau` [N·m] ×3.
const SCALARS: usize = 11;
/// Per frame, the `Float32` geometry: the platform's rotation `Q(x)` and the desired
/// `Q(x_d)` as quaternions `(x, y, z, w)`, then `w_1..3`, then `v_1..3` (unit, world
/// frame).
const GEOMETRY: usize = 26;

/// The page of `frames` on the robot `params`, with the error-norm `history` (`(t [s],
/// |e_x| [rad])`), `samples` the run's sample count, `fps` the frames' display rate.
pub(super) fn render(
    params: &ModelParams,
    frames: &[Frame],
    history: &[(f64, f64)],
    samples: usize,
    fps: f64,
    meta: &Meta,
) -> Result<String, ReplayError> {
    let mut scalars = Vec::with_capacity(frames.len() * SCALARS);
    let mut geometry = Vec::with_capacity(frames.len() * GEOMETRY);
    for f in frames {
        let pose = numeric::pose(params, &f.x).map_err(|source| ReplayError::Pose {
            origin: meta.source.clone(),
            model: params.name.clone(),
            t: f.t,
            x_deg: f.x.map(f64::to_degrees).into(),
            source: Box::new(source),
        })?;
        scalars.push(f.t);
        scalars.extend(f.x.iter().chain(f.x_d.iter()));
        scalars.push(f.e_norm);
        scalars.extend(f.tau.iter());
        let (q_d, _) = numeric::frames(&f.x_d);
        for q in [pose.q, q_d] {
            let unit = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(q));
            geometry.extend([unit.i, unit.j, unit.k, unit.w].map(|c| c as f32));
        }
        for l in &pose.limbs {
            geometry.extend(l.w.iter().map(|&c| c as f32));
        }
        for l in &pose.limbs {
            geometry.extend(l.v.iter().map(|&c| c as f32));
        }
    }
    let axes = |f: fn(&rsp_model::params::Limb) -> Vec3| -> Vec<[f64; 3]> {
        params.limbs.iter().map(|l| f(l).into()).collect()
    };
    let first = frames.first().map_or(0.0, |f| f.t);
    let last = frames.last().map_or(0.0, |f| f.t);
    let data = serde_json::json!({
        "version": DATA_VERSION,
        "title": meta.title,
        "source": meta.source,
        "model": {
            "name": params.name,
            "alpha1_rad": params.alpha1,
            "alpha2_rad": params.alpha2,
            "u": axes(|l| l.u),
            "v0": axes(|l| l.v0),
            "w0": axes(|l| l.w0),
            "platform_com_m": <[f64; 3]>::from(params.platform.com),
        },
        "samples": samples,
        "start_s": first,
        "end_s": last,
        "fps": fps,
        "frames": {
            "count": frames.len(),
            "scalars": SCALARS,
            "scalars_f64": encode_base64(&f64_bytes(&scalars)),
            "geometry": GEOMETRY,
            "geometry_f32": encode_base64(&f32_bytes(&geometry)),
        },
        "history": {
            "count": history.len(),
            "t_f64": encode_base64(&f64_bytes(&history.iter().map(|h| h.0).collect::<Vec<_>>())),
            "e_norm_f64": encode_base64(&f64_bytes(&history.iter().map(|h| h.1).collect::<Vec<_>>())),
        },
    });
    // In a <script> element only "</script" would end the data early; `<` only occurs in
    // JSON strings, where `\u003c` is the same character.
    let data = data.to_string().replace('<', "\\u003c");
    Ok(fill(&[
        ("{{title}}", &escape_html(&meta.title)),
        ("{{data}}", &data),
        ("{{three}}", THREE),
        ("{{viewer}}", VIEWER),
    ]))
}

/// The template with each marker replaced once, in the order they appear in it.
fn fill(parts: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(TEMPLATE.len() + parts.iter().map(|p| p.1.len()).sum::<usize>());
    let mut rest = TEMPLATE;
    while let Some((start, (marker, text))) = parts
        .iter()
        .filter_map(|p| rest.find(p.0).map(|i| (i, p)))
        .min_by_key(|(i, _)| *i)
    {
        out.push_str(&rest[..start]);
        out.push_str(text);
        rest = &rest[start + marker.len()..];
    }
    out.push_str(rest);
    out
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|c| c.to_le_bytes()).collect()
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|c| c.to_le_bytes()).collect()
}

/// Standard base64 (RFC 4648 §4, with padding).
pub fn encode_base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            out.push(if i <= chunk.len() {
                char::from(ALPHABET[((n >> shift) & 63) as usize])
            } else {
                '='
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648s_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(encode_base64(plain.as_bytes()), coded, "{plain:?}");
        }
        assert_eq!(encode_base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn nothing_inlined_closes_its_script_element_early() {
        for (name, text) in [("three", THREE), ("viewer", VIEWER)] {
            assert!(
                !text.to_ascii_lowercase().contains("</script"),
                "{name} contains </script"
            );
        }
        for marker in ["{{title}}", "{{data}}", "{{three}}", "{{viewer}}"] {
            assert_eq!(TEMPLATE.matches(marker).count(), 1, "{marker}");
        }
    }

    #[test]
    fn markers_are_filled_once_and_inserted_text_is_not_searched() {
        let filled = fill(&[
            ("{{title}}", "{{data}}"),
            ("{{data}}", "D"),
            ("{{three}}", "T"),
            ("{{viewer}}", "V"),
        ]);
        assert_eq!(filled.matches("{{data}}").count(), 1);
        assert!(!filled.contains("{{three}}") && !filled.contains("{{viewer}}"));
    }
}
