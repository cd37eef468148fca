//! An experiment spread over MPI ranks (`--features mpi`): the results directory is byte for
//! byte the single process's for 1, 2 and 4 ranks, and a rerun with another number of ranks
//! finishes the same bytes. Needs `mpirun` (Open MPI) on the path.

use std::path::Path;
use std::process::Command;

#[path = "it/snapshot.rs"]
mod snapshot;
use snapshot::snapshot;

const TINY: &str = include_str!("fixtures/tiny-experiment.toml");
const BIN: &str = env!("CARGO_BIN_EXE_islands");

/// `mpirun`, with the flags this machine needs.
fn mpirun() -> Command {
    let mut c = Command::new("mpirun");
    // Open MPI refuses root without it (CI runs as root); more ranks than cores.
    if unsafe { libc::geteuid() } == 0 {
        c.arg("--allow-run-as-root");
    }
    c.arg("--oversubscribe");
    c
}

/// A job that is killed, with its ranks, if the test ends first.
struct Job(std::process::Child);

impl Drop for Job {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Job {
    /// Its exit status, failing the test if it takes longer than `seconds`.
    fn wait(&mut self, seconds: u64) -> std::process::ExitStatus {
        let started = std::time::Instant::now();
        loop {
            if let Some(status) = self.0.try_wait().unwrap() {
                return status;
            }
            assert!(
                started.elapsed().as_secs() < seconds,
                "still running after {seconds} s"
            );
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
    }
}

/// `islands run FILE --out OUT --quiet --threads 1`, under `mpirun -n ranks` (none: alone),
/// in at most 5 minutes.
fn run(ranks: Option<u32>, file: &Path, out: &Path) {
    run_files(ranks, &[file], out);
}

/// [`run`] of several files, their runs one pool, each into OUT/its name.
fn run_files(ranks: Option<u32>, files: &[&Path], out: &Path) {
    let mut command = match ranks {
        Some(n) => {
            let mut c = mpirun();
            c.args(["-n", &n.to_string(), BIN]);
            c
        }
        None => Command::new(BIN),
    };
    command.arg("run").args(files).arg("--out").arg(out);
    command.args(["--quiet", "--threads", "1"]);
    command.stdout(std::process::Stdio::null());
    let mut job = Job(command.spawn().expect("mpirun (Open MPI) is on the path"));
    assert!(
        job.wait(300).success(),
        "{ranks:?} ranks, into {}",
        out.display()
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
    // An experiment of many arms (its text beyond MPI's eager limit, 4 KB here).
    let arms: String = (0..30)
        .map(|k| {
            format!(
                "\n[arms.more-{k}]\nprotocol = \"standard\"\nruns = 1\npopulation = 5\n\
                 positions = [{}]\nmax_births = 2\ntarget = 325.0\n",
                k % 9
            )
        })
        .collect();
    let wide = d.path().join("wide.toml");
    std::fs::write(&wide, format!("{TINY}{arms}")).unwrap();
    assert!(std::fs::metadata(&wide).unwrap().len() > 4096);
    run(None, &wide, &d.path().join("wide-alone"));
    run(Some(2), &wide, &d.path().join("wide-2"));
    assert_eq!(
        snapshot(&d.path().join("wide-2")),
        snapshot(&d.path().join("wide-alone"))
    );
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

#[test]
fn experiments_run_as_one_pool_over_ranks_write_the_bytes_of_each_run_alone() {
    let d = tempfile::tempdir().unwrap();
    // Two experiments in two worlds, so that every job must run in its own.
    let second = format!("{TINY}\n[world]\nbox_radius = 18.0\n");
    let (a, b) = (d.path().join("a.toml"), d.path().join("b.toml"));
    std::fs::write(&a, TINY).unwrap();
    std::fs::write(&b, second).unwrap();
    run(None, &a, &d.path().join("alone-a"));
    run(None, &b, &d.path().join("alone-b"));
    let expected = [
        snapshot(&d.path().join("alone-a")),
        snapshot(&d.path().join("alone-b")),
    ];
    assert_ne!(expected[0], expected[1]);
    for ranks in [None, Some(3)] {
        let out = d.path().join(format!("pool-{ranks:?}"));
        run_files(ranks, &[&a, &b], &out);
        assert_eq!(snapshot(&out.join("a")), expected[0], "{ranks:?} ranks");
        assert_eq!(snapshot(&out.join("b")), expected[1], "{ranks:?} ranks");
    }
}

/// The processes of this program whose environment says they are rank `rank` of an Open
/// MPI job and whose command line names `out`.
fn ranks_processes(rank: u32, out: &Path) -> Vec<i32> {
    let wanted = format!("OMPI_COMM_WORLD_RANK={rank}");
    let out = out.display().to_string();
    std::fs::read_dir("/proc")
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<i32>().ok())
        .filter(|pid| {
            let read =
                |what: &str| std::fs::read(format!("/proc/{pid}/{what}")).unwrap_or_default();
            let exe = std::fs::read_link(format!("/proc/{pid}/exe")).unwrap_or_default();
            let words = |bytes: Vec<u8>| -> Vec<String> {
                bytes
                    .split(|&b| b == 0)
                    .map(|w| String::from_utf8_lossy(w).into_owned())
                    .collect()
            };
            exe.ends_with("islands")
                && words(read("environ")).contains(&wanted)
                && words(read("cmdline")).contains(&out)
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
    let mut command = mpirun();
    command
        .args(["-n", "3", BIN, "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--threads", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    let mut job = Job(command.spawn().unwrap());
    let mut victims = Vec::new();
    for _ in 0..200 {
        victims = ranks_processes(2, &out);
        if !victims.is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert_eq!(victims.len(), 1, "one rank 2: {victims:?}");
    std::thread::sleep(std::time::Duration::from_millis(500));
    unsafe { libc::kill(victims[0], libc::SIGKILL) };
    // The job ends, and fails, instead of waiting for the dead rank.
    assert!(!job.wait(60).success());
    // What it left resumes, without MPI, to the files of an uninterrupted run.
    run(None, &file, &out);
    let whole = d.path().join("whole");
    run(None, &file, &whole);
    assert_eq!(snapshot(&out), snapshot(&whole));
}
