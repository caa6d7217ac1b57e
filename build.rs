//! Embeds the commit pmm is built from (`PMM_COMMIT`, written into every output
//! folder's `outputs.json`): `git rev-parse HEAD`, with `-modified` when tracked files
//! differ from it, or `unknown` outside a git checkout (a source package).

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = match git(&["rev-parse", "HEAD"]) {
        Some(head) if !head.is_empty() => {
            let modified = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if modified {
                format!("{head}-modified")
            } else {
                head
            }
        }
        _ => "unknown".to_string(),
    };
    println!("cargo:rustc-env=PMM_COMMIT={commit}");
    println!("cargo:rerun-if-changed=build.rs");
    // A commit, a checkout or an edit of a tracked file changes the answer; a path
    // that does not exist would make cargo run this script on every build.
    for p in [
        ".git/HEAD",
        ".git/index",
        ".git/refs",
        ".git/packed-refs",
        "src",
    ] {
        if Path::new(p).exists() {
            println!("cargo:rerun-if-changed={p}");
        }
    }
}
