//! Arrays of an exact length from JSON and TOML (`rsp_model::exact_length`).

use serde::Deserialize;

#[derive(Debug, Deserialize)]
struct Sample {
    #[serde(deserialize_with = "rsp_model::exact_length::array")]
    v: [f64; 3],
    #[serde(deserialize_with = "rsp_model::exact_length::rows")]
    m: [[u8; 2]; 2],
}

fn error(json: &str) -> String {
    serde_json::from_str::<Sample>(json)
        .unwrap_err()
        .to_string()
}

#[test]
fn only_the_exact_length_is_accepted() {
    let s: Sample = serde_json::from_str(r#"{"v":[1,2,3],"m":[[1,2],[3,4]]}"#).unwrap();
    assert_eq!((s.v, s.m), ([1.0, 2.0, 3.0], [[1, 2], [3, 4]]));
    for (json, says) in [
        (
            r#"{"v":[1,2],"m":[[1,2],[3,4]]}"#,
            "invalid length 2, expected an array of length 3",
        ),
        (
            r#"{"v":[1,2,3,4],"m":[[1,2],[3,4]]}"#,
            "invalid length 4, expected an array of length 3",
        ),
        (
            r#"{"v":[],"m":[[1,2],[3,4]]}"#,
            "invalid length 0, expected an array of length 3",
        ),
        (
            r#"{"v":[1,2,3],"m":[[1,2],[3,4],[5,6]]}"#,
            "invalid length 3, expected an array of length 2",
        ),
        (
            r#"{"v":[1,2,3],"m":[[1,2],[3,4,5]]}"#,
            "invalid length 3, expected an array of length 2",
        ),
        (
            r#"{"v":[1,2,"x"],"m":[[1,2],[3,4]]}"#,
            "invalid type: string \"x\", expected f64",
        ),
    ] {
        let e = error(json);
        assert!(e.contains(says), "{json}: {e}");
    }
    let e = toml::from_str::<Sample>("v = [0, 0, -9.81, 100]\nm = [[1, 2], [3, 4]]\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("invalid length 4, expected an array of length 3"),
        "{e}"
    );
    assert!(e.contains("line 1"), "{e}");
}
