//! What the test binaries share: where example-robot-data's robots are.

use std::process::Command;

/// The robots' folder, where `robot:NAME` is read: `MOTIONFORCE_ROBOTS`, or
/// what the installed Python package finds.
pub fn robots_folder() -> Option<String> {
    if let Ok(dir) = std::env::var(motionforce::robots::ENV) {
        return Some(dir);
    }
    let out = Command::new("python3")
        .args([
            "-c",
            "from motionforce import robots; print(robots.folder())",
        ])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Runs the test `name` again in a process of its own with
/// `MOTIONFORCE_ROBOTS` set, where it is not set here (`robot:NAME` is read
/// there); true when it did, and the caller returns.
pub fn rerun_with_robots(name: &str) -> bool {
    if std::env::var_os(motionforce::robots::ENV).is_some() {
        return false;
    }
    let folder = robots_folder().expect(
        "example-robot-data's robots/ folder: set MOTIONFORCE_ROBOTS, or pip install 'motionforce[robots]'",
    );
    let out = Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--nocapture"])
        .env(motionforce::robots::ENV, folder)
        .output()
        .unwrap();
    let shown = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && shown.contains("1 passed"),
        "{shown}"
    );
    true
}
