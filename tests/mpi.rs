//! An experiment spread over MPI ranks (`--features mpi`): the results directory is byte for
//! byte the single process's for 1, 2 and 4 ranks, and a rerun with another number of ranks
//! finishes the same bytes. Needs `mpirun` (Open MPI) on the path.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

const TINY: &str = include_str!("fixtures/tiny-experiment.toml");
const BIN: &str = env!("CARGO_BIN_EXE_islands");

/// Every file under `dir` by relative path, with its bytes; the lock file aside.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if !path.ends_with(".islands.lock") {
                let name = path.strip_prefix(dir).unwrap().display().to_string();
                files.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// `islands run FILE --out OUT --quiet --threads 1`, under `mpirun -n ranks` (none: alone).
fn run(ranks: Option<u32>, file: &Path, out: &Path) {
    let mut command = match ranks {
        Some(n) => {
            let mut c = Command::new("mpirun");
            // Open MPI refuses root without it (CI runs as root); more ranks than cores.
            if unsafe { libc::geteuid() } == 0 {
                c.arg("--allow-run-as-root");
            }
            c.args(["--oversubscribe", "-n", &n.to_string(), BIN]);
            c
        }
        None => Command::new(BIN),
    };
    command.arg("run").arg(file).arg("--out").arg(out);
    command.args(["--quiet", "--threads", "1"]);
    let output = command.output().expect("mpirun (Open MPI) is on the path");
    assert!(
        output.status.success(),
        "{ranks:?} ranks: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn any_number_of_ranks_writes_the_bytes_of_one_process_and_resumes_them() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("tiny.toml");
    std::fs::write(&file, TINY).unwrap();
    let alone = d.path().join("alone");
    run(None, &file, &alone);
    let expected = snapshot(&alone);
    assert!(expected.len() > 10, "{:?}", expected.keys());
    for ranks in [1, 2, 4] {
        let out = d.path().join(format!("ranks-{ranks}"));
        run(Some(ranks), &file, &out);
        assert_eq!(snapshot(&out), expected, "{ranks} ranks");
    }
    // Interrupted: some runs gone, one history too. Resumed by 2 ranks, then by 4.
    for (ranks, gone) in [(2, "islands/run-001"), (4, "standard/run-000")] {
        let out = d.path().join("ranks-4");
        for (name, _) in expected.iter().filter(|(n, _)| n.starts_with(gone)) {
            std::fs::remove_file(out.join(name)).unwrap();
        }
        run(Some(ranks), &file, &out);
        assert_eq!(snapshot(&out), expected, "resumed by {ranks} ranks");
    }
}

/// The processes whose environment says they are rank `rank` of an Open MPI job.
fn ranks_processes(rank: u32) -> Vec<i32> {
    let wanted = format!("OMPI_COMM_WORLD_RANK={rank}");
    std::fs::read_dir("/proc")
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<i32>().ok())
        .filter(|pid| {
            let environ = std::fs::read(format!("/proc/{pid}/environ")).unwrap_or_default();
            let exe = std::fs::read_link(format!("/proc/{pid}/exe")).unwrap_or_default();
            exe.ends_with("islands") && environ.split(|&b| b == 0).any(|v| v == wanted.as_bytes())
        })
        .collect()
}

#[test]
fn a_killed_worker_ends_the_job_and_a_rerun_finishes_it() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("long.toml");
    // Long enough to be killed in the middle: many births per run.
    let long = TINY
        .replace("max_births = 6", "max_births = 600")
        .replace("max_births = 4\n", "max_births = 300\n");
    std::fs::write(&file, &long).unwrap();
    let out = d.path().join("out");
    let mut command = Command::new("mpirun");
    if unsafe { libc::geteuid() } == 0 {
        command.arg("--allow-run-as-root");
    }
    let mut job = command
        .args(["--oversubscribe", "-n", "3", BIN, "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--threads", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut victims = Vec::new();
    for _ in 0..200 {
        victims = ranks_processes(2);
        if !victims.is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert_eq!(victims.len(), 1, "one rank 2: {victims:?}");
    std::thread::sleep(std::time::Duration::from_millis(500));
    unsafe { libc::kill(victims[0], libc::SIGKILL) };
    // The job ends, and fails, instead of waiting for the dead rank.
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = job.try_wait().unwrap() {
            break status;
        }
        assert!(
            started.elapsed().as_secs() < 60,
            "the job still runs a minute after a rank died"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    assert!(!status.success());
    // What it left resumes, without MPI, to the files of an uninterrupted run.
    run(None, &file, &out);
    let whole = d.path().join("whole");
    run(None, &file, &whole);
    assert_eq!(snapshot(&out), snapshot(&whole));
}
