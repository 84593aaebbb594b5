//! Reading a replay page back, independently of the code that writes it: its data object,
//! its base64 arrays (a decoder of its own) and its frames; and a run's sample of a smooth
//! motion to make pages of.

use rsp_runtime::Vec3;
use rsp_sim::Sample;

/// The page's data object.
pub fn data(html: &str) -> serde_json::Value {
    let start = html
        .find(r#"<script type="application/json" id="replay-data">"#)
        .expect("the data element")
        + r#"<script type="application/json" id="replay-data">"#.len();
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end]).expect("JSON")
}

/// Standard base64, decoded (an independent decoder, not the encoder's inverse).
pub fn base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let n = chunk
            .iter()
            .take_while(|&&c| c != b'=')
            .fold((0u32, 0), |(acc, k), &c| {
                (acc | (u32::from(value(c)) << (18 - 6 * k)), k + 1)
            });
        out.extend(&n.0.to_be_bytes()[1..n.1]);
    }
    out
}

pub fn f64s(v: &serde_json::Value) -> Vec<f64> {
    base64(v.as_str().unwrap())
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

pub fn f32s(v: &serde_json::Value) -> Vec<f32> {
    base64(v.as_str().unwrap())
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Per frame: `[t, x(3), x_d(3), |e|, tau(3)]`.
pub fn frames(d: &serde_json::Value) -> Vec<Vec<f64>> {
    let s = d["frames"]["scalars"].as_u64().unwrap() as usize;
    f64s(&d["frames"]["scalars_f64"])
        .chunks(s)
        .map(<[f64]>::to_vec)
        .collect()
}

/// A smooth motion in the workspace at time `t` [s], with an error `e` and torques.
pub fn sample(t: f64) -> Sample {
    let x_d = Vec3::new(0.1 * (0.7 * t).sin(), 0.4 * (1.3 * t).sin(), 0.05 * t.cos());
    let e = Vec3::new(0.01 * t.cos(), -0.02 * (2.0 * t).sin(), 0.003);
    Sample {
        t,
        x_d,
        x: x_d - e,
        e,
        tau: Vec3::new(t, -t, 0.5),
        ..Sample::default()
    }
}
