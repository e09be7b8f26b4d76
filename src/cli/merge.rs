//! `derail merge DIR… --out OUT`: combine the outputs of `derail sweep --shard I/N`
//! runs into the files one unsharded run writes (bit-identical, except the wall
//! times of timing.csv). The boundaries are recomputed from the merged runs by
//! the same search, answering every run from the shards (a missing run is an
//! error, never a new run).

use crate::error::Error;
use crate::sweep::grid::Shard;
use crate::sweep::store::{self, Cache, Manifest};
use crate::sweep::{execute, Context, McapPolicy, MissingRun, Plan};
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Shard output directories (every shard of one sweep).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Merged output directory (`--out` is accepted too, as before).
    #[arg(long = "out-dir", alias = "out", value_name = "DIR")]
    pub out: PathBuf,
}

fn copy_mcaps(from: &Path, to: &Path) -> crate::Result<()> {
    let src = from.join("mcap");
    let Ok(entries) = std::fs::read_dir(&src) else {
        return Ok(());
    };
    let dst = to.join("mcap");
    std::fs::create_dir_all(&dst).map_err(|e| Error::output(&dst, e))?;
    for e in entries.flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "mcap") {
            let target = dst.join(e.file_name());
            std::fs::copy(&p, &target).map_err(|err| Error::output(&target, err))?;
        }
    }
    Ok(())
}

/// Merge shard directories into `out`; returns the merged manifest.
pub fn merge(dirs: &[PathBuf], out: &Path) -> crate::Result<Manifest> {
    let mut cache = Cache::new();
    let mut base: Option<Manifest> = None;
    let mut seen: Vec<usize> = Vec::new();
    let mut count = None;
    for d in dirs {
        let where_ = d.join(store::MANIFEST).display().to_string();
        let m = store::load_results(d, &mut cache)?.ok_or_else(|| {
            Error::input(
                d.display().to_string(),
                "-",
                "no grid.csv: the shard has not finished (resume it first)",
            )
        })?;
        let shard = match &m.shard {
            Some(s) => Shard::parse(s).map_err(|_| Error::input(&where_, "shard", s.clone()))?,
            None => Shard::ALL,
        };
        if *count.get_or_insert(shard.count) != shard.count {
            return Err(Error::input(&where_, "shard", "shards of different splits"));
        }
        if seen.contains(&shard.index) {
            return Err(Error::input(
                &where_,
                "shard",
                format!("shard {} given twice", shard.spelling()),
            ));
        }
        seen.push(shard.index);
        let whole = Manifest { shard: None, ..m };
        match &base {
            None => base = Some(whole),
            Some(b) if *b != whole => {
                return Err(Error::input(
                    &where_,
                    "-",
                    format!(
                        "shard of a different sweep: {}",
                        b.differences(&whole).join("; ")
                    ),
                ))
            }
            Some(_) => {}
        }
    }
    let manifest = base.ok_or_else(|| Error::input("merge", "-", "no directories"))?;
    let n = count.unwrap_or(1);
    if seen.len() != n {
        let missing: Vec<String> = (0..n)
            .filter(|i| !seen.contains(i))
            .map(|i| format!("{i}/{n}"))
            .collect();
        return Err(Error::input(
            "merge",
            "shard",
            format!("missing shards {}", missing.join(", ")),
        ));
    }
    let mut plan = Plan::from_manifest(&manifest)?;
    plan.mcap = McapPolicy::None; // logs are copied from the shards, never re-run
    std::fs::create_dir_all(out).map_err(|e| Error::output(out, e))?;
    let pb = ProgressBar::hidden();
    let ctx = Context {
        runner: &MissingRun,
        cache: &cache,
        journal: None,
        progress: &pb,
        dir: out,
    };
    let result = execute(&plan, &ctx, 1)?;
    store::write_manifest(out, &manifest)?;
    for d in dirs {
        copy_mcaps(d, out)?;
    }
    crate::sweep::write_results(out, &result)?;
    Ok(manifest)
}

/// Run the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let m = merge(&args.dirs, &args.out)?;
    outln!(
        "merged {} shard(s) of sweep {} into {}",
        args.dirs.len(),
        m.runner,
        args.out.display()
    );
    Ok(())
}
