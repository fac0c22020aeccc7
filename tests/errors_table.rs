//! Every row of the tables in docs/errors.md, run: the command (from tests/fixtures, with `OUT`
//! a scratch directory) must exit with the documented status, print the documented text on
//! stdout or stderr, and never panic. The document is the test's table, so the two cannot drift.

use std::path::{Path, PathBuf};
use std::process::Command;

/// One table row: where it is in the document, the command's arguments, the exit status and the
/// text the output must contain.
struct Row {
    line: usize,
    args: Vec<String>,
    status: i32,
    text: String,
}

/// The code span of a table cell: `text`, or `` text `` when the text holds a backtick.
fn code(cell: &str) -> Option<&str> {
    if let Some(rest) = cell.strip_prefix("``") {
        return Some(rest[..rest.find("``")?].trim());
    }
    let rest = cell.strip_prefix('`')?;
    Some(&rest[..rest.find('`')?])
}

/// The rows of every table whose second column is a `clamp …` command.
fn rows(document: &str, out: &Path) -> Vec<Row> {
    let mut rows = Vec::new();
    for (i, line) in document.lines().enumerate() {
        let cells: Vec<&str> = line.trim().split('|').map(str::trim).collect();
        // "| case | `command` | status | `text` |" splits into 6 cells, empty at both ends.
        if cells.len() != 6 {
            continue;
        }
        let Some(command) = code(cells[2]).and_then(|c| c.strip_prefix("clamp ")) else {
            continue;
        };
        let status = cells[3].parse().unwrap_or_else(|_| {
            panic!(
                "docs/errors.md:{}: exit status {:?} is not a number",
                i + 1,
                cells[3]
            )
        });
        let text = code(cells[4])
            .unwrap_or_else(|| panic!("docs/errors.md:{}: the message needs backticks", i + 1));
        rows.push(Row {
            line: i + 1,
            args: command
                .split_whitespace()
                .map(|a| a.replace("OUT", &out.display().to_string()))
                .collect(),
            status,
            text: text.to_string(),
        });
    }
    rows
}

#[test]
fn every_documented_bad_input_gives_its_documented_error() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let document = std::fs::read_to_string(root.join("docs/errors.md")).expect("docs/errors.md");
    let out: PathBuf = std::env::temp_dir().join(format!("clamp-errors-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let rows = rows(&document, &out);
    assert!(
        rows.len() >= 100,
        "only {} rows found in docs/errors.md",
        rows.len()
    );

    let mut failures = Vec::new();
    for row in &rows {
        let output = Command::new(env!("CARGO_BIN_EXE_clamp"))
            .args(&row.args)
            .current_dir(root.join("tests/fixtures"))
            .env("RAYON_NUM_THREADS", "2")
            .output()
            .expect("run clamp");
        let printed = format!(
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
        let status = output.status.code();
        let mut problems = Vec::new();
        if status != Some(row.status) {
            problems.push(format!("exit status {status:?}, documented {}", row.status));
        }
        if !printed.contains(&row.text) {
            problems.push(format!("the output lacks {:?}", row.text));
        }
        if printed.contains("panicked") || printed.contains("RUST_BACKTRACE") {
            problems.push("it panicked".into());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "docs/errors.md:{}: clamp {}: {}\n--- output:\n{}",
                row.line,
                row.args.join(" "),
                problems.join("; "),
                printed.trim_end()
            ));
        }
    }
    std::fs::remove_dir_all(&out).ok();
    assert!(
        failures.is_empty(),
        "{} of {} rows disagree with docs/errors.md:\n\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n\n")
    );
}
