//! The runtime side of `codegen/contract.json`: the parameter vector (the contract's
//! names, rspm's `PARAMETERS`, the committed parametric graph's `parameters` and the
//! emitted `PARAMETERS` agree, and `to_vector` puts each value under its name) and the
//! runtime's value types (their fields are the interface outputs). The emitter's side is
//! `codegen/tests/contract.rs`.

use rsp_test_support as common;

use rsp_model::params::{PARAMETER_COUNT, PARAMETERS, STANDARD_PARAMETERS};
use rsp_model::shipped::ankle_3rcc_parametric;
use rsp_runtime::generated::Diagnostics;
use rsp_runtime::{Acceleration, Dynamics, Kinematics, Terms, Vec3};
use serde_json::Value;

fn json(relative: &str) -> Value {
    let text = std::fs::read_to_string(common::root().join(relative)).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn names(list: &Value) -> Vec<String> {
    list.as_array()
        .unwrap()
        .iter()
        .map(|p| match p {
            Value::String(s) => s.clone(),
            p => p["name"].as_str().unwrap().to_owned(),
        })
        .collect()
}

#[test]
fn every_reader_has_the_contracts_parameters() {
    let contract = names(&json("codegen/contract.json")["parameters"]);
    assert_eq!(contract.len(), PARAMETER_COUNT);
    assert_eq!(PARAMETERS.as_slice(), contract.as_slice());
    assert_eq!(ankle_3rcc_parametric::PARAMETERS, PARAMETERS);
    let graph = names(&json("generated/ankle-3rcc.parametric.json")["parameters"]);
    assert_eq!(graph, contract);
}

/// The value a parameter name refers to, read from `params` independently of
/// `to_vector`'s const-resolved slots.
fn by_name(params: &rsp_model::ModelParams, name: &str) -> f64 {
    let xyz = |v: &Vec3, c: &str| match c {
        "x" => v.x,
        "y" => v.y,
        "z" => v.z,
        _ => panic!("{name}"),
    };
    let parts: Vec<&str> = name.split('.').collect();
    match parts.as_slice() {
        ["cos_alpha2"] => params.alpha2.cos(),
        ["mode_sign"] => params.working_mode.sign(),
        ["gravity", c] => xyz(&params.gravity, c),
        ["friction", "coulomb_rate"] => params.friction.coulomb_rate,
        ["friction", kind, joint] => {
            let j = joint.parse::<usize>().unwrap() - 1;
            match *kind {
                "viscous" => params.friction.viscous[j],
                "coulomb" => params.friction.coulomb[j],
                _ => panic!("{name}"),
            }
        }
        [body @ ("proximal" | "distal" | "platform"), rest @ ..] => {
            let b = match *body {
                "proximal" => &params.proximal,
                "distal" => &params.distal,
                _ => &params.platform,
            };
            match rest {
                ["mass"] => b.mass,
                ["com", c] => xyz(&b.com, c),
                ["inertia", e] => {
                    let (r, c) = match *e {
                        "xx" => (0, 0),
                        "yy" => (1, 1),
                        "zz" => (2, 2),
                        "xy" => (0, 1),
                        "xz" => (0, 2),
                        "yz" => (1, 2),
                        _ => panic!("{name}"),
                    };
                    b.inertia[(r, c)]
                }
                _ => panic!("{name}"),
            }
        }
        [axis_limb, c] => {
            let (axis, limb) = axis_limb.split_at(axis_limb.len() - 1);
            let l = &params.limbs[limb.parse::<usize>().unwrap() - 1];
            match axis {
                "u" => xyz(&l.u, c),
                "v0" => xyz(&l.v0, c),
                "w0" => xyz(&l.w0, c),
                _ => panic!("{name}"),
            }
        }
        _ => panic!("{name}"),
    }
}

/// The default robot with friction coefficients that differ from each other and from
/// every other parameter.
fn with_friction() -> rsp_model::ModelParams {
    let mut params = common::default_model().params().clone();
    params.friction = rsp_model::params::JointFriction {
        viscous: Vec3::new(0.011, 0.012, 0.013),
        coulomb: Vec3::new(0.021, 0.022, 0.023),
        coulomb_rate: 0.031,
    };
    params
}

#[test]
fn standard_parameters_put_each_value_under_its_name() {
    // Mass, first moment m r and inertia about O, I_c + m (|r|^2 1 - r r^T), entry by
    // entry, computed here from the body data by name.
    let params = with_friction();
    let pi = params.standard_parameters();
    for (k, name) in STANDARD_PARAMETERS.iter().enumerate() {
        let parts: Vec<&str> = name.split('.').collect();
        let body = |b: &str| match b {
            "proximal" => params.proximal,
            "distal" => params.distal,
            _ => params.platform,
        };
        let want = match parts.as_slice() {
            ["friction", kind, _] => by_name(&params, &format!("friction.{kind}.{}", parts[2])),
            [b, "mass"] => body(b).mass,
            [b, "first_moment", c] => body(b).mass * by_name(&params, &format!("{b}.com.{c}")),
            [b, "inertia_o", e] => {
                let body = body(b);
                let (r, c) = match *e {
                    "xx" => (0, 0),
                    "yy" => (1, 1),
                    "zz" => (2, 2),
                    "xy" => (0, 1),
                    "xz" => (0, 2),
                    _ => (1, 2),
                };
                let delta = if r == c { 1.0 } else { 0.0 };
                body.inertia[(r, c)]
                    + body.mass * (body.com.norm_squared() * delta - body.com[r] * body.com[c])
            }
            _ => panic!("{name}"),
        };
        assert!(
            (pi[k] - want).abs() <= 1e-15 * want.abs().max(1e-12),
            "{name}: {} against {want}",
            pi[k]
        );
    }
}

#[test]
fn to_vector_puts_each_value_under_its_name() {
    // A model file whose parameters all differ, so that a swap cannot pass unseen.
    let params = with_friction();
    let p = params.to_vector();
    for (name, value) in PARAMETERS.iter().zip(p) {
        assert_eq!(value.to_bits(), by_name(&params, name).to_bits(), "{name}");
    }
    let mut distinct: Vec<u64> = p.iter().map(|v| v.to_bits()).collect();
    distinct.sort_unstable();
    distinct.dedup();
    assert!(
        distinct.len() > 30,
        "too few distinct values to tell the entries apart"
    );
}

/// The field names of a value type, from its `Debug` form (`Name { a: .., b: .. }`).
fn fields(debug: &str) -> Vec<String> {
    let body = &debug[debug.find('{').unwrap() + 1..debug.rfind('}').unwrap()];
    let (mut out, mut depth, mut segment) = (Vec::new(), 0, String::new());
    for ch in body.chars().chain([',']) {
        match ch {
            '[' | '(' | '{' => depth += 1,
            ']' | ')' | '}' => depth -= 1,
            _ => {}
        }
        if ch == ',' && depth == 0 {
            if let Some((name, _)) = segment.split_once(':') {
                out.push(name.trim().to_owned());
            }
            segment.clear();
        } else {
            segment.push(ch);
        }
    }
    out.sort();
    out
}

#[test]
fn the_runtime_value_types_have_the_contracts_outputs() {
    let contract = json("codegen/contract.json");
    let debug = |ty: &str| match ty {
        "Kinematics" => format!("{:?}", Kinematics::default()),
        "Dynamics" => format!("{:?}", Dynamics::default()),
        "Terms" => format!("{:?}", Terms::default()),
        "Acceleration" => format!("{:?}", Acceleration::default()),
        other => panic!("the contract names a runtime type `{other}` this test lacks"),
    };
    let interface = contract["interface"].as_array().unwrap();
    assert_eq!(interface.len(), 4);
    for f in interface {
        let mut want = names(&f["outputs"]);
        want.sort();
        assert_eq!(
            fields(&debug(f["type"].as_str().unwrap())),
            want,
            "{}",
            f["name"]
        );
    }
    let mut diagnostics = names(&contract["diagnostics"]);
    diagnostics.sort();
    assert_eq!(
        fields(&format!("{:?}", Diagnostics::default())),
        diagnostics
    );
}
