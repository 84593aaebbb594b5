//! The deployment files run the sweep the CLI defines: the
//! Kubernetes Indexed Job and its merge Job (`deploy/k8s/`) and the Slurm job scripts
//! (`deploy/slurm/`) are each run here as their scheduler would run them — the manifests'
//! commands with `$(JOB_COMPLETION_INDEX)` expanded and their volumes mounted on scratch
//! folders, the batch scripts with the environment Slurm gives an array task — with the
//! built `rspm` on `sweeps/smoke.toml`. Every shard must write its shard files, and the
//! merge must write what the unsharded sweep writes, byte for byte.
//! (`scripts/test-slurm.sh` runs the same scripts on a real one-node Slurm cluster.)

use rsp_test_support as common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::root;

use crate::{scratch, stderr};
use yaml_rust2::{Yaml, YamlLoader};

/// The small sweep the tests run.
const SPEC: &str = "sweeps/smoke.toml";
/// The files of a merged (and unsharded) sweep that must be equal byte for byte.
const MERGED: [&str; 4] = ["rows.parquet", "sweep.json", "summary.json", "report.md"];
/// The files a shard writes.
const SHARD: [&str; 2] = ["rows.parquet", "sweep.json"];

/// Runs the unsharded sweep of `spec` into `out` (the reference a merge must equal; the
/// same spec path as the shards', in case the manifest names it).
fn unsharded(spec: &Path, out: &Path) {
    let o = run(Command::new(env!("CARGO_BIN_EXE_rspm"))
        .arg("sweep")
        .arg(spec)
        .arg("--out")
        .arg(out));
    assert!(o.status.success(), "the unsharded sweep: {}", stderr(&o));
}

fn run(c: &mut Command) -> Output {
    c.current_dir(root()).output().unwrap()
}

/// Asserts that `dir` holds the merged sweep: the files of the unsharded run in
/// `reference`, byte for byte.
fn assert_merged_equals(dir: &Path, reference: &Path, what: &str) {
    for f in MERGED {
        let merged = std::fs::read(dir.join(f))
            .unwrap_or_else(|e| panic!("{what}: no {f} in {}: {e}", dir.display()));
        let reference = std::fs::read(reference.join(f)).unwrap();
        assert!(
            merged == reference,
            "{what}: {f} differs from the unsharded sweep's"
        );
    }
}

/// Asserts that `dir` holds one shard's files and not the merged sweep's others.
fn assert_shard(dir: &Path, what: &str) {
    for f in SHARD {
        let len = std::fs::metadata(dir.join(f))
            .unwrap_or_else(|e| panic!("{what}: no {f} in {}: {e}", dir.display()))
            .len();
        assert!(len > 0, "{what}: {f} is empty");
    }
    assert!(
        !dir.join("summary.json").exists(),
        "{what}: a shard writes no summary"
    );
}

// --- Kubernetes --------------------------------------------------------------------------

/// The YAML documents of `deploy/k8s/<name>`.
fn manifests(name: &str) -> Vec<Yaml> {
    let path = root().join("deploy/k8s").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    YamlLoader::load_from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The one document of `kind` named `name`.
fn object<'a>(docs: &'a [Yaml], kind: &str, name: &str) -> &'a Yaml {
    let found: Vec<&Yaml> = docs
        .iter()
        .filter(|d| {
            d["kind"].as_str() == Some(kind) && d["metadata"]["name"].as_str() == Some(name)
        })
        .collect();
    assert_eq!(found.len(), 1, "one {kind} named {name}");
    found[0]
}

/// A field that must be a string.
fn string<'a>(y: &'a Yaml, what: &str) -> &'a str {
    y.as_str()
        .unwrap_or_else(|| panic!("{what} is {y:?}, not a string"))
}

/// A field that must be a list.
fn list<'a>(y: &'a Yaml, what: &str) -> &'a [Yaml] {
    y.as_vec()
        .unwrap_or_else(|| panic!("{what} is {y:?}, not a list"))
}

/// The one container of a Job and its pod spec.
fn container(job: &Yaml) -> (&Yaml, &Yaml) {
    let pod = &job["spec"]["template"]["spec"];
    assert_eq!(pod["restartPolicy"].as_str(), Some("Never"));
    let containers = list(&pod["containers"], "containers");
    assert_eq!(containers.len(), 1, "one container");
    (pod, &containers[0])
}

/// The container's command line: `command` then `args`, every entry a string (a number
/// or a bare `true` would not reach the program as written).
fn command_line(c: &Yaml) -> Vec<String> {
    let mut line: Vec<String> = list(&c["command"], "command")
        .iter()
        .map(|a| string(a, "a command entry").to_owned())
        .collect();
    if !c["args"].is_badvalue() {
        line.extend(
            list(&c["args"], "args")
                .iter()
                .map(|a| string(a, "an args entry").to_owned()),
        );
    }
    line
}

/// Kubernetes' expansion of `$(NAME)` in a command from the container's environment
/// (`$$` stands for `$`); an unknown name would reach the program literally, so it
/// fails here.
fn expand(arg: &str, env: &BTreeMap<&str, String>) -> String {
    let mut out = String::new();
    let mut rest = arg;
    while let Some(at) = rest.find('$') {
        out.push_str(&rest[..at]);
        rest = &rest[at..];
        if let Some(after) = rest.strip_prefix("$$") {
            out.push('$');
            rest = after;
        } else if let Some(after) = rest.strip_prefix("$(") {
            let end = after.find(')').expect("a closed $(NAME)");
            let name = &after[..end];
            out.push_str(env.get(name).unwrap_or_else(|| {
                panic!("`{arg}` refers to $({name}), which the pod does not set")
            }));
            rest = &after[end + 1..];
        } else {
            out.push('$');
            rest = &rest[1..];
        }
    }
    out.push_str(rest);
    out
}

/// The container's mount points mapped to scratch folders, one per volume, under `base`
/// (the same volume in two manifests maps to the same folder). A ConfigMap volume gets
/// each item's file from the repository (its key the file's name, its path the file's
/// path), as `kubectl create configmap NAME --from-file=PATH...` (deploy/k8s/README.md)
/// makes it: a file the sweep reads and the ConfigMap lacks fails the run.
fn mounts(pod: &Yaml, c: &Yaml, base: &Path) -> Vec<(String, PathBuf)> {
    let volumes = list(&pod["volumes"], "volumes");
    list(&c["volumeMounts"], "volumeMounts")
        .iter()
        .map(|m| {
            let name = string(&m["name"], "a mount's volume");
            let at = string(&m["mountPath"], "a mountPath");
            let v = volumes
                .iter()
                .find(|v| v["name"].as_str() == Some(name))
                .unwrap_or_else(|| panic!("no volume {name}"));
            let dir = if let Some(claim) = v["persistentVolumeClaim"]["claimName"].as_str() {
                base.join(format!("pvc-{claim}"))
            } else {
                let map = string(&v["configMap"]["name"], "a volume's configMap or claim");
                let dir = base.join(format!("configmap-{map}"));
                for item in list(&v["configMap"]["items"], "the ConfigMap's items") {
                    let path = string(&item["path"], "an item's path");
                    let key = Path::new(path).file_name().unwrap().to_str().unwrap();
                    assert_eq!(
                        item["key"].as_str(),
                        Some(key),
                        "{path}: the key is its file name"
                    );
                    let file = dir.join(path);
                    std::fs::create_dir_all(file.parent().unwrap()).unwrap();
                    std::fs::copy(root().join(path), &file)
                        .unwrap_or_else(|e| panic!("{path}: not a file of the repository: {e}"));
                }
                dir
            };
            std::fs::create_dir_all(&dir).unwrap();
            (at.to_owned(), dir)
        })
        .collect()
}

/// A path inside the container, as the scratch path its mount maps it to.
fn local(arg: &str, mounts: &[(String, PathBuf)]) -> String {
    for (at, dir) in mounts {
        if let Some(rest) = arg.strip_prefix(at.as_str())
            && (rest.is_empty() || rest.starts_with('/'))
        {
            return format!("{}{rest}", dir.display());
        }
    }
    arg.to_owned()
}

/// Runs a container's command line, `rspm` being the built binary, after `expand` and
/// `local`; returns the output and the mapped arguments.
fn run_container(
    line: &[String],
    env: &BTreeMap<&str, String>,
    mounts: &[(String, PathBuf)],
) -> (Output, Vec<String>) {
    assert_eq!(
        line.first().map(String::as_str),
        Some("rspm"),
        "the image's rspm"
    );
    let args: Vec<String> = line[1..]
        .iter()
        .map(|a| local(&expand(a, env), mounts))
        .collect();
    let o = run(Command::new(env!("CARGO_BIN_EXE_rspm")).args(&args));
    (o, args)
}

/// The value after `flag` in `args`.
fn flag<'a>(args: &'a [String], flag: &str) -> &'a str {
    let at = args
        .iter()
        .position(|a| a == flag)
        .unwrap_or_else(|| panic!("no {flag} in {args:?}"));
    &args[at + 1]
}

#[test]
fn the_indexed_job_runs_every_shard_and_the_merge_job_merges_them() {
    let base = scratch("deploy-k8s");
    let docs = manifests("sweep-indexed-job.yaml");
    let job = object(&docs, "Job", "rspm-sweep-shards");
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    let completions = spec["completions"].as_i64().expect("completions");
    let parallelism = spec["parallelism"].as_i64().expect("parallelism");
    assert!(completions >= 1 && (1..=completions).contains(&parallelism));
    let (pod, c) = container(job);
    let line = command_line(c);
    assert_eq!(&line[..2], ["rspm", "sweep"], "the shard runs rspm sweep");
    // Its claim is the file's own PersistentVolumeClaim.
    for v in list(&pod["volumes"], "volumes") {
        if let Some(claim) = v["persistentVolumeClaim"]["claimName"].as_str() {
            object(&docs, "PersistentVolumeClaim", claim);
        }
    }
    let shard_mounts = mounts(pod, c, &base);
    // The sweep file, as the shards read it.
    let spec = PathBuf::from(local(&line[2], &shard_mounts));
    // The worker threads are the CPUs the pod requests.
    let cpu = string(&c["resources"]["requests"]["cpu"], "the CPU request");
    assert_eq!(flag(&line, "--jobs"), cpu, "--jobs is the CPU request");

    let mut shard_dirs = Vec::new();
    for index in 0..completions {
        let env = BTreeMap::from([("JOB_COMPLETION_INDEX", index.to_string())]);
        let (o, args) = run_container(&line, &env, &shard_mounts);
        let what = format!("index {index}: rspm {}", args.join(" "));
        assert!(o.status.success(), "{what}: {}", stderr(&o));
        assert_eq!(
            flag(&args, "--shard"),
            format!("{index}/{completions}"),
            "{what}"
        );
        let out = PathBuf::from(flag(&args, "--out"));
        assert_shard(&out, &what);
        shard_dirs.push(out);
    }

    let docs = manifests("sweep-merge-job.yaml");
    let merge = object(&docs, "Job", "rspm-sweep-merge");
    let (pod, c) = container(merge);
    let line = command_line(c);
    assert_eq!(
        &line[..3],
        ["rspm", "sweep", "merge"],
        "the merge runs rspm sweep merge"
    );
    let (o, args) = run_container(&line, &BTreeMap::new(), &mounts(pod, c, &base));
    let what = format!("the merge Job: rspm {}", args.join(" "));
    assert!(o.status.success(), "{what}: {}", stderr(&o));
    // It names exactly the folders the indices wrote, in order.
    let named: Vec<PathBuf> = args[2..args.len() - 2].iter().map(PathBuf::from).collect();
    assert_eq!(named, shard_dirs, "{what}");
    unsharded(&spec, &base.join("unsharded"));
    assert_merged_equals(
        Path::new(flag(&args, "--out")),
        &base.join("unsharded"),
        &what,
    );
}

// --- Slurm -------------------------------------------------------------------------------

/// Runs `deploy/slurm/<script>` as a Slurm batch job would (bash, the `#SBATCH` lines
/// being comments) with `env` and the built rspm as `RSPM`.
fn sbatch(script: &str, env: &[(&str, String)]) -> Output {
    run(Command::new("bash")
        .arg(root().join("deploy/slurm").join(script))
        .env("RSPM", env!("CARGO_BIN_EXE_rspm"))
        .envs(env.iter().map(|(k, v)| (k, v))))
}

/// The environment Slurm gives task `id` of an array of `count` tasks from `min` to `max`.
fn array_task(id: u32, min: u32, max: u32, count: u32) -> Vec<(&'static str, String)> {
    vec![
        ("SLURM_ARRAY_TASK_ID", id.to_string()),
        ("SLURM_ARRAY_TASK_MIN", min.to_string()),
        ("SLURM_ARRAY_TASK_MAX", max.to_string()),
        ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
        ("SLURM_CPUS_PER_TASK", "1".to_owned()),
    ]
}

#[test]
fn the_slurm_array_tasks_run_their_shards_and_the_merge_job_merges_them() {
    let out = scratch("deploy-slurm");
    let spec = root().join(SPEC).display().to_string();
    let shared = [
        ("SWEEP_SPEC", spec),
        ("SWEEP_OUT", out.display().to_string()),
    ];
    // Tasks 0, 1 and 3 of `--array=0-3`, the shard count from the array's size; shard 2
    // rerun alone (`--array=2`), the count from SWEEP_SHARDS as submit.sh sets it.
    let tasks = [
        (array_task(0, 0, 3, 4), None),
        (array_task(1, 0, 3, 4), None),
        (array_task(2, 2, 2, 1), Some("4")),
        (array_task(3, 0, 3, 4), None),
    ];
    for (i, (env, shards)) in tasks.into_iter().enumerate() {
        let mut env = env;
        env.extend(shared.iter().cloned());
        env.extend(shards.map(|n| ("SWEEP_SHARDS", n.to_owned())));
        let o = sbatch("sweep-array.sbatch", &env);
        let what = format!("array task {i}");
        assert!(o.status.success(), "{what}: {}", stderr(&o));
        assert!(
            String::from_utf8_lossy(&o.stdout).contains(&format!("shard {i} of 4")),
            "{what}: {}",
            String::from_utf8_lossy(&o.stdout)
        );
        assert_shard(&out.join(format!("shards/{i}")), &what);
    }
    let mut env = vec![("SWEEP_SHARDS", "4".to_owned())];
    env.extend(shared.iter().cloned());
    let o = sbatch("sweep-merge.sbatch", &env);
    assert!(o.status.success(), "the merge job: {}", stderr(&o));
    let reference = scratch("deploy-slurm-unsharded");
    unsharded(&root().join(SPEC), &reference);
    assert_merged_equals(&out.join("merged"), &reference, "the Slurm merge job");
}

#[test]
fn the_slurm_array_task_refuses_what_is_not_a_shard() {
    let out = scratch("deploy-slurm-refused");
    let shared = [
        ("SWEEP_SPEC", root().join(SPEC).display().to_string()),
        ("SWEEP_OUT", out.display().to_string()),
    ];
    let with_count = |mut env: Vec<(&'static str, String)>, n: &str| {
        env.push(("SWEEP_SHARDS", n.to_owned()));
        env
    };
    for (env, says) in [
        // Outside an array.
        (vec![], "SLURM_ARRAY_TASK_ID is '', not a number"),
        // `--array=1-4` and `--array=0-6:2`, with no shard count: not 0-3.
        (array_task(1, 1, 4, 4), "task ids must be 0-3 for 4 shards"),
        (array_task(2, 0, 6, 4), "task ids must be 0-3 for 4 shards"),
        // Task 4 of 4 shards.
        (
            with_count(array_task(4, 4, 4, 1), "4"),
            "task 4 is not a shard of 4",
        ),
        (
            with_count(array_task(0, 0, 0, 1), "four"),
            "SWEEP_SHARDS is 'four'",
        ),
    ] {
        let mut env = env;
        env.extend(shared.iter().cloned());
        let o = sbatch("sweep-array.sbatch", &env);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
    assert!(!out.join("shards").exists(), "nothing ran");
    // A merge without its shard count.
    let o = sbatch("sweep-merge.sbatch", &shared);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("SWEEP_SHARDS is ''"), "{}", stderr(&o));
}

/// Every `#SBATCH` line is one long option with its value (`--name=value`), as sbatch
/// reads them; and the scripts run `rspm sweep` as the CLI spells it (checked by running
/// them above).
#[test]
fn the_batch_scripts_request_resources_in_long_options() {
    for script in ["sweep-array.sbatch", "sweep-merge.sbatch"] {
        let text = std::fs::read_to_string(root().join("deploy/slurm").join(script)).unwrap();
        let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("#SBATCH")).collect();
        assert_eq!(lines.len(), 5, "{script}: its requests");
        for l in lines {
            let option = l
                .strip_prefix("#SBATCH ")
                .unwrap_or_else(|| panic!("{script}: `{l}`"));
            let (name, value) = option
                .split_once('=')
                .unwrap_or_else(|| panic!("{script}: `{l}`"));
            assert!(
                name.starts_with("--") && !value.is_empty() && !value.contains(' '),
                "{script}: `{l}`"
            );
        }
        for needed in ["--job-name=", "--time=", "--mem=", "--cpus-per-task="] {
            assert!(
                text.contains(&format!("#SBATCH {needed}")),
                "{script}: no {needed}"
            );
        }
    }
}
