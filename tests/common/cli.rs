//! The `recontour` command on a case store file, for the command-line tests.

use std::path::Path;
use std::process::{Command, Output};

/// The command with its store and the audit log's actor set.
pub fn bin(db: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_recontour"));
    c.env("RECONTOUR_DB", db).env("RECONTOUR_ACTOR", "test expert");
    c
}

pub fn run(db: &Path, args: &[&str]) -> Output {
    bin(db).args(args).output().expect("runs")
}

/// Standard output of a command that must succeed.
pub fn ok(db: &Path, args: &[&str]) -> String {
    let o = run(db, args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard error of a command that must exit with `code`.
pub fn fails(db: &Path, args: &[&str], code: i32) -> String {
    let o = run(db, args);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {}", String::from_utf8_lossy(&o.stdout));
    String::from_utf8_lossy(&o.stderr).into_owned()
}
