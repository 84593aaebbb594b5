//! `rspm export-fmu`: a scenario's controller or plant as an FMI 2.0 co-simulation unit
//! (docs/fmi.md).

use std::io::{Cursor, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use rsp_experiment::output::{self, Inputs};
use rsp_experiment::scenario::{self, ControllerKind};
use rspm_c::fmi::{Kind, UnitFile, description::UNIT_FILE, model_description};
use sha2::{Digest, Sha256};
use zip::write::SimpleFileOptions;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (TOML, docs/scenario-file.md).
    #[arg(value_name = "SCENARIO")]
    scenario: PathBuf,
    /// Which unit: the scenario's controller, or its plant.
    #[arg(long, value_enum)]
    kind: UnitKind,
    /// The controller (default: the scenario's first).
    #[arg(long, value_name = "NAME", value_parser = super::controller_kind())]
    controller: Option<ControllerKind>,
    /// The FMU to write.
    #[arg(long, value_name = "FILE.fmu")]
    out: PathBuf,
    /// The shared library to pack as the FMU's binary (default: librspm.so beside this
    /// rspm; `cargo build --release -p rspm-c` makes it).
    #[arg(long, value_name = "LIBRARY")]
    library: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum UnitKind {
    Controller,
    Plant,
}

/// A file of the FMU's `resources/`.
pub struct Resource {
    name: &'static str,
    bytes: Vec<u8>,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let kind = match args.kind {
        UnitKind::Controller => Kind::Controller,
        UnitKind::Plant => Kind::Plant,
    };
    let library = match &args.library {
        Some(path) => path.clone(),
        None => std::env::current_exe()
            .context("the path of this rspm")?
            .with_file_name("librspm.so"),
    };
    let unit = Unit::of(&args.scenario, kind, args.controller)?;
    let binary = std::fs::read(&library).with_context(|| {
        format!(
            "cannot read the FMU's binary {} (build it with `cargo build --release -p rspm-c`, or give --library)",
            library.display()
        )
    })?;
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let file = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    zip.start_file("modelDescription.xml", file)?;
    zip.write_all(unit.description.as_bytes())?;
    zip.start_file(
        format!("binaries/linux64/{}.so", kind.model_identifier()),
        file.unix_permissions(0o755),
    )?;
    zip.write_all(&binary)?;
    for r in &unit.resources {
        zip.start_file(format!("resources/{}", r.name), file)?;
        zip.write_all(&r.bytes)?;
    }
    let bytes = zip.finish()?.into_inner();
    let inputs = Inputs::of([&args.scenario, &library]);
    output::write_file(&args.out, &bytes, &inputs)?;
    println!(
        "wrote {} ({} of {}; {})",
        args.out.display(),
        unit.what,
        unit.scenario,
        output::size_text(bytes.len() as u64)
    );
    Ok(ExitCode::SUCCESS)
}

/// An FMU's parts but its binary: its model description and the files of its
/// `resources/` (the scenario, the files it names, and `fmu.toml`).
pub struct Unit {
    /// `modelDescription.xml`.
    pub description: String,
    /// The files of `resources/`.
    pub resources: Vec<Resource>,
    /// The model description's GUID.
    pub guid: String,
    /// "the stbc controller", "the plant".
    what: String,
    /// The scenario's name.
    scenario: String,
}

impl Unit {
    /// The unit `kind` of the scenario at `path` (a controller unit: of `controller`, by
    /// default the scenario's first), checked: the scenario its resources hold reads back
    /// as the same unit.
    pub fn of(path: &Path, kind: Kind, controller: Option<ControllerKind>) -> anyhow::Result<Self> {
        let scenario = scenario::load(path)?;
        let controller = controller
            .or_else(|| scenario.controllers.first().copied())
            .context("the scenario names no controller: give --controller")?;
        if kind == Kind::Plant && !scenario.faults.is_empty() {
            bail!(
                "{}: the plant unit injects no faults (rspm simulate and rspm faults do): remove its [[faults]]",
                path.display()
            );
        }
        if kind == Kind::Controller && controller.needs_lpm() && scenario.lpm.is_none() {
            bail!(
                "`{}` compensates the ankle: the scenario has no [lpm]",
                controller.name()
            );
        }
        let mut resources = resources(path)?;
        let packed = unpacked(&resources)?;
        let describe = |guid: &str| model_description(kind, controller, &packed, guid);
        let same =
            packed.plant == scenario.plant && packed.controller_model == scenario.controller_model;
        if !same || describe("") != model_description(kind, controller, &scenario, "") {
            bail!(
                "the scenario read back from the FMU's resources differs from {}",
                path.display()
            );
        }
        let guid = guid(&describe(""), &resources);
        let unit = UnitFile {
            kind,
            controller: (kind == Kind::Controller).then(|| controller.name().to_owned()),
            scenario: "scenario.toml".into(),
            guid: guid.clone(),
        };
        resources.push(Resource {
            name: UNIT_FILE,
            bytes: toml::to_string(&unit)?.into_bytes(),
        });
        Ok(Self {
            description: describe(&guid),
            resources,
            guid,
            what: match kind {
                Kind::Controller => format!("the {} controller", controller.name()),
                Kind::Plant => "the plant".to_owned(),
            },
            scenario: scenario.name,
        })
    }

    /// Writes the resources into `dir` (an unpacked FMU's `resources/`).
    pub fn write_resources(&self, dir: &Path) -> anyhow::Result<()> {
        std::fs::create_dir_all(dir)?;
        for r in &self.resources {
            std::fs::write(dir.join(r.name), &r.bytes)?;
        }
        Ok(())
    }
}

/// The scenario file and the files it names, as the FMU's `resources/` holds them: the
/// scenario with its robot's model file (the built-in one's where it names none), the
/// controllers' model file if it names one, and its patient profile beside it.
fn resources(path: &Path) -> anyhow::Result<Vec<Resource>> {
    let (mut file, _, base) = scenario::read(path)?;
    // The robot's model file, the built-in one's text where the scenario names none.
    let bytes = match &file.plant_model {
        Some(model) => {
            std::fs::read(base.join(model)).with_context(|| format!("the plant model {model}"))?
        }
        None => rsp_model::model_file::DEFAULT_TEXT.as_bytes().to_vec(),
    };
    let mut out = vec![Resource {
        name: "plant-model.toml",
        bytes,
    }];
    file.plant_model = Some("plant-model.toml".into());
    if let Some(model) = &file.controller_model.model {
        let bytes = std::fs::read(base.join(model))
            .with_context(|| format!("the controllers' model {model}"))?;
        out.push(Resource {
            name: "controller-model.toml",
            bytes,
        });
        file.controller_model.model = Some("controller-model.toml".into());
    }
    if let Some(safety) = &mut file.safety {
        let bytes = std::fs::read(base.join(&safety.profile))
            .with_context(|| format!("the patient profile {}", safety.profile))?;
        out.push(Resource {
            name: "profile.toml",
            bytes,
        });
        safety.profile = "profile.toml".into();
    }
    out.push(Resource {
        name: "scenario.toml",
        bytes: toml::to_string(&file)?.into_bytes(),
    });
    Ok(out)
}

/// The scenario of `resources`, read back from a folder of them.
fn unpacked(resources: &[Resource]) -> anyhow::Result<scenario::Scenario> {
    let dir = tempfile::tempdir()?;
    for r in resources {
        std::fs::write(dir.path().join(r.name), &r.bytes)?;
    }
    scenario::load(dir.path().join("scenario.toml"))
        .context("the scenario as the FMU's resources hold it")
}

/// The FMU's GUID: a digest of its model description (without the GUID) and resources.
fn guid(description: &str, resources: &[Resource]) -> String {
    let mut digest = Sha256::new();
    digest.update(description.as_bytes());
    for r in resources {
        digest.update(r.name.as_bytes());
        digest.update(&r.bytes);
    }
    let hex: String = digest
        .finalize()
        .iter()
        .take(16)
        .map(|b| format!("{b:02x}"))
        .collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}
