//! The MuJoCo export (`rsp_model::mjcf`): the model file's numbers, the joints at home,
//! friction as the hinges' damping and frictionloss.

use rsp_model::NumericModel;
use rsp_model::mjcf::{SolverSettings, mjcf};
use rsp_model::model_file;
use rsp_model::numeric::pose;
use rsp_model::params::{JointFriction, ModelParams};
use rsp_model::rsp_runtime::Vec3;
use rsp_model::rsp_runtime::nalgebra::{Matrix3, Vector3};

fn default_params() -> ModelParams {
    model_file::load_default().unwrap()
}

#[test]
fn bodies_carry_the_model_files_numbers_and_joints_start_at_home() {
    let params = default_params();
    let text = mjcf(&params, &SolverSettings::default()).unwrap();
    assert_eq!(text.matches(r#"mass="0.51131""#).count(), 3);
    assert_eq!(text.matches(r#"mass="0.37098""#).count(), 3);
    assert_eq!(text.matches(r#"mass="0.52241""#).count(), 1);
    assert!(text.contains(r#"pos="0.0 0.0 -0.08""#));
    let home = pose(&params, &Vec3::zeros()).unwrap();
    for (i, limb) in home.limbs.iter().enumerate() {
        let n = i + 1;
        assert!(text.contains(&format!(r#"name="theta{n}" type="hinge""#)));
        assert!(text.contains(&format!(r#"ref="{:?}""#, limb.theta)));
        assert!(text.contains(&format!(r#"ref="{:?}""#, limb.beta)));
        assert!(text.contains(&format!(r#"<motor name="tau{n}" joint="theta{n}""#)));
        assert!(text.contains(&format!(r#"<connect name="loop{n}" body1="distal{n}""#)));
    }
    assert!(text.contains(r#"gravity="0.0 0.0 -9.81""#));
}

#[test]
fn joint_friction_is_the_actuated_hinges_damping_and_frictionloss() {
    let mut params = default_params();
    let plain = mjcf(&params, &SolverSettings::default()).unwrap();
    assert!(!plain.contains("damping") && !plain.contains("frictionloss"));
    params.friction = JointFriction {
        viscous: Vector3::new(0.01, 0.0, 0.03),
        coulomb: Vector3::new(0.2, 0.25, 0.0),
        coulomb_rate: 0.01,
    };
    let text = mjcf(&params, &SolverSettings::default()).unwrap();
    let hinge = |n: usize| {
        text.lines()
            .find(|l| l.contains(&format!(r#"name="theta{n}""#)))
            .unwrap()
            .to_owned()
    };
    assert!(hinge(1).contains(r#"damping="0.01""#) && hinge(1).contains(r#"frictionloss="0.2""#));
    assert!(!hinge(2).contains("damping") && hinge(2).contains(r#"frictionloss="0.25""#));
    assert!(hinge(3).contains(r#"damping="0.03""#) && !hinge(3).contains("frictionloss"));
    assert!(
        !text
            .lines()
            .any(|l| l.contains("beta") && l.contains("damping"))
    );
}

#[test]
fn body_frames_are_rotations() {
    let params = default_params();
    let bodies = NumericModel::new(params).bodies(&Vec3::zeros()).unwrap();
    for b in bodies {
        let r = b.rotation;
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
    }
}
