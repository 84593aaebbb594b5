//! `rsp-size [--functions NAME,NAME,...] LABEL=FIRMWARE.elf...`: the code size of firmware
//! images, read from their ELF files, as one Markdown table with a column per image:
//! - the allocated sections and the flash they take (code, read-only and initialised data);
//! - each named generated function: every symbol whose Rust path ends in `::NAME` or
//!   continues with a generic instantiation `::NAME::<…>` (the f64 and f32 copies); a
//!   name `Type::method` is that type's inherent method (`Supervisor::step`);
//! - the code per crate (the first segment of each function's path).
//!
//! Sizes are the ELF's own (`st_size` of each function symbol, `sh_size` of each section).

use std::collections::{BTreeMap, BTreeSet};
use std::process::ExitCode;

use object::{Object, ObjectSection, ObjectSymbol, SectionKind, SymbolKind};

fn main() -> ExitCode {
    match run(std::env::args().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rsp-size: {e}");
            eprintln!("usage: rsp-size [--functions NAME,NAME,...] LABEL=FIRMWARE.elf...");
            ExitCode::FAILURE
        }
    }
}

/// What one image holds.
struct Image {
    label: String,
    /// `(section, bytes)` of the allocated sections, in file order.
    sections: Vec<(String, u64)>,
    /// Code, read-only data and initialised data [bytes].
    flash: u64,
    /// Each function symbol's demangled name (without its hash) and size [bytes].
    functions: BTreeMap<String, u64>,
}

fn run(args: Vec<String>) -> Result<(), String> {
    let mut names: Vec<String> = Vec::new();
    let mut images = Vec::new();
    let mut args = args.into_iter();
    while let Some(arg) = args.next() {
        if arg == "--functions" {
            let list = args.next().ok_or("--functions needs a list")?;
            names.extend(list.split(',').filter(|s| !s.is_empty()).map(String::from));
        } else {
            let (label, path) = arg
                .split_once('=')
                .ok_or_else(|| format!("`{arg}` is not LABEL=FIRMWARE.elf"))?;
            images.push(read(label, path).map_err(|e| format!("{path}: {e}"))?);
        }
    }
    if images.is_empty() {
        return Err("no image given".into());
    }
    print_table(&images, &names);
    Ok(())
}

fn read(label: &str, path: &str) -> Result<Image, String> {
    let data = std::fs::read(path).map_err(|e| e.to_string())?;
    let file = object::File::parse(&*data).map_err(|e| e.to_string())?;
    let mut sections = Vec::new();
    let mut flash = 0;
    for section in file.sections() {
        let in_flash = match section.kind() {
            SectionKind::Text
            | SectionKind::ReadOnlyData
            | SectionKind::ReadOnlyString
            | SectionKind::Data => true,
            SectionKind::UninitializedData => false,
            _ => continue,
        };
        if section.size() == 0 {
            continue;
        }
        let name = section.name().map_err(|e| e.to_string())?;
        sections.push((name.to_string(), section.size()));
        if in_flash {
            flash += section.size();
        }
    }
    let mut functions = BTreeMap::new();
    for symbol in file.symbols() {
        if symbol.kind() != SymbolKind::Text || symbol.size() == 0 {
            continue;
        }
        let name = symbol.name().map_err(|e| e.to_string())?;
        *functions
            .entry(format!("{:#}", rustc_demangle::demangle(name)))
            .or_default() += symbol.size();
    }
    Ok(Image {
        label: label.to_string(),
        sections,
        flash,
        functions,
    })
}

/// Whether the demangled `symbol` is the generated function `name` (or one of its
/// instantiations), not a method of the same name (`<… as …>::terms`); or, for a `name`
/// `Type::method`, that inherent method (`<path::Type>::method`).
fn is_function(symbol: &str, name: &str) -> bool {
    if let Some((ty, method)) = name.rsplit_once("::") {
        return symbol.starts_with('<') && symbol.ends_with(&format!("::{ty}>::{method}"));
    }
    !symbol.starts_with('<')
        && (symbol.ends_with(&format!("::{name}")) || symbol.contains(&format!("::{name}::<")))
}

/// The crate a demangled function path names first: `rsp_runtime` for
/// `<rsp_runtime::control::stbc::Stbc as …>::step`; unmangled symbols as the compiler's
/// soft-float helpers (`__aeabi_dmul`, …) or the start-up code (cortex-m-rt's `Reset`,
/// its default handlers, `main`).
fn crate_of(name: &str) -> &str {
    let path = name.trim_start_matches(['<', '&']);
    match path.find("::") {
        Some(end) => &path[..end],
        None if path.starts_with("__aeabi") => "__aeabi_* (soft-float helpers)",
        None => "start-up (Reset, handlers, main)",
    }
}

fn print_table(images: &[Image], names: &[String]) {
    let cells = |value: &dyn Fn(&Image) -> Option<u64>| {
        images
            .iter()
            .map(|i| value(i).map_or("–".to_string(), |v| v.to_string()))
            .collect::<Vec<_>>()
            .join(" | ")
    };
    let header: Vec<&str> = images.iter().map(|i| i.label.as_str()).collect();
    println!("| bytes | {} |", header.join(" | "));
    println!("| --- |{}", " ---: |".repeat(images.len()));

    let sections: BTreeSet<&str> = images
        .iter()
        .flat_map(|i| i.sections.iter().map(|(n, _)| n.as_str()))
        .collect();
    for section in &sections {
        let size = |i: &Image| i.sections.iter().find(|(n, _)| n == section).map(|s| s.1);
        println!("| section `{section}` | {} |", cells(&size));
    }
    println!(
        "| **flash** (code + read-only + initialised data) | {} |",
        cells(&|i| Some(i.flash))
    );

    for name in names {
        let symbols: BTreeSet<&str> = images
            .iter()
            .flat_map(|i| i.functions.keys().map(String::as_str))
            .filter(|s| is_function(s, name))
            .collect();
        if symbols.is_empty() {
            println!(
                "| `{name}` (in no image: inlined or unused) | {} |",
                cells(&|_| None)
            );
        }
        for symbol in symbols {
            println!(
                "| `{symbol}` | {} |",
                cells(&|i| i.functions.get(symbol).copied())
            );
        }
    }

    let per_crate = |i: &Image| {
        let mut sums: BTreeMap<String, u64> = BTreeMap::new();
        for (name, size) in &i.functions {
            *sums.entry(crate_of(name).to_string()).or_default() += size;
        }
        sums
    };
    let sums: Vec<BTreeMap<String, u64>> = images.iter().map(per_crate).collect();
    let crates: BTreeSet<&String> = sums.iter().flat_map(BTreeMap::keys).collect();
    let mut crates: Vec<&String> = crates.into_iter().collect();
    crates.sort_by_key(|c| std::cmp::Reverse(sums.iter().filter_map(|s| s.get(*c)).max()));
    for name in crates {
        let row: Vec<String> = sums
            .iter()
            .map(|s| s.get(name).map_or("–".to_string(), u64::to_string))
            .collect();
        println!("| code of `{name}` | {} |", row.join(" | "));
    }
}
