//! The identified robot as a model file: the nominal file with its bodies and joint
//! friction replaced by those of the consistent standard parameters, checked by the
//! model-file loader before it is handed back.

use rsp_model::model_file::{self, BodySpec, FrictionSpec, ModelFile};
use rsp_model::params::{Body, ModelParams};

use crate::IdentifyError;

/// `body` as a model file writes it.
fn spec(body: &Body) -> BodySpec {
    let i = body.inertia;
    let symmetric = (i + i.transpose()) * 0.5;
    BodySpec {
        mass_kg: body.mass,
        com_m: body.com.into(),
        inertia_kg_m2: [0, 1, 2].map(|r| [0, 1, 2].map(|c| symmetric[(r, c)])),
    }
}

/// The text of the model file of `identified`, from the nominal file `nominal` (its
/// geometry, gravity and thresholds kept) under the name `name`, with `description`.
///
/// # Errors
/// A name or a body the model-file checks refuse (the message names the field).
pub fn model_file_text(
    nominal: &ModelFile,
    identified: &ModelParams,
    name: &str,
    description: String,
) -> Result<String, IdentifyError> {
    let mut file = nominal.clone();
    file.name = name.to_owned();
    file.description = description;
    file.bodies.proximal = spec(&identified.proximal);
    file.bodies.distal = spec(&identified.distal);
    file.bodies.platform = spec(&identified.platform);
    file.friction = FrictionSpec::from(identified.friction);
    let text = toml::to_string(&file)
        .map_err(|e| IdentifyError::Data(format!("the identified model cannot be written: {e}")))?;
    model_file::load_str(&text, "the identified model")
        .map_err(|e| IdentifyError::Data(e.to_string()))?;
    Ok(text)
}
