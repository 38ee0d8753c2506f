//! A run killed with SIGKILL at random moments and resumed (`quicksand resume`) ends
//! bit-identical to the run that was not stopped: every history, plot, saved state and
//! ParaView file byte for byte, and the final simulation state (the last checkpoint's) bit for
//! bit. The manifest and the log differ only in wall times and timestamps, so they are left
//! out. One resume also finds its newest checkpoint cut short (as a kill during a write
//! would leave it without the atomic rename) and goes on from the one before it.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant, SystemTime};

const BIN: &str = env!("CARGO_BIN_EXE_quicksand");

fn scenario(dir: &Path) -> PathBuf {
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/deposit_1200_resettled.json");
    let text = format!(
        "format = \"quicksand-scenario-1\"\nname = \"resume\"\n[deposit]\nfile = {:?}\n\
         grains = 1200\nside_x_mm = 24.0\nside_y_mm = 24.0\n[steps]\nrelax_ms = 0.3\n\
         [shaking]\namplitude_g = 0.25\nfrequency_hz = 50.0\nramp_up_end_s = 0.01\n\
         hold_end_s = 0.02\nramp_down_end_s = 0.03\npost_shaking_s = 0.01\n[output]\n\
         record_every_s = 1.2e-5\ndepths_m = [0.15, 0.3]\nsphere_radius_mm = 4.0\n\
         profile_every_s = 1.2e-4\nvtk_every_s = 0.0004\n\
         checkpoint_every_s = 0.0002\n",
        fixture.display().to_string()
    );
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("resume.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn quicksand(args: &[&str]) -> std::process::Output {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "quicksand {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Starts `quicksand run` into `folder` and kills it with SIGKILL after `after`; whether it
/// had finished by then.
fn run_killed(scenario: &Path, folder: &Path, after: Duration) -> bool {
    let mut child = Command::new(BIN)
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            folder.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    kill_after(&mut child, after)
}

fn resume_killed(folder: &Path, after: Duration) -> bool {
    let mut child = Command::new(BIN)
        .args(["resume", folder.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    kill_after(&mut child, after)
}

fn kill_after(child: &mut std::process::Child, after: Duration) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < after {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "the run failed before it was killed");
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    false
}

/// Every file of the run folder but the manifest, the log and the checkpoints, by path.
fn files(folder: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![folder.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let name = p.strip_prefix(folder).unwrap().display().to_string();
            if ["manifest.json", "run.log"].contains(&name.as_str())
                || name.starts_with("checkpoint")
            {
                continue;
            }
            out.push((name, std::fs::read(&p).unwrap()));
        }
    }
    out.sort();
    out
}

fn final_state(folder: &Path) -> Vec<u8> {
    let ck: quicksand::experiment::RunCheckpoint =
        quicksand::io::framed::read(&folder.join(quicksand::experiment::CHECKPOINT)).unwrap();
    assert!(ck.finished());
    postcard::to_allocvec(ck.simulation()).unwrap()
}

#[test]
fn a_run_killed_at_random_moments_and_resumed_ends_bit_identical() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("out/tests/resume");
    let _ = std::fs::remove_dir_all(&dir);
    let path = scenario(&dir);
    let whole = dir.join("whole");
    let t0 = Instant::now();
    quicksand(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
    ]);
    let wall = t0.elapsed();
    // Kill moments drawn afresh each time (printed, so a failure names them): any moment must
    // do, before the first checkpoint, between two, during a write.
    let nanos = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64;
    let mut u = nanos;
    let mut draw = |lo: f64, hi: f64| {
        u = u
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = (u >> 11) as f64 / (1u64 << 53) as f64;
        wall.mul_f64(lo + (hi - lo) * x)
    };
    // First folder: killed early (maybe before any checkpoint), then twice more while
    // resuming; the last resume runs to the end.
    let a = dir.join("killed");
    let kills = [draw(0.05, 0.3), draw(0.2, 0.5), draw(0.2, 0.5)];
    eprintln!("uninterrupted run {wall:?}; kills after {kills:?} (seed {nanos})");
    let mut done = run_killed(&path, &a, kills[0]);
    for (k, &after) in kills[1..].iter().enumerate() {
        if done {
            break;
        }
        if k == 1 {
            // The newest checkpoint cut short: the resume goes on from the one before it.
            let ck = a.join(quicksand::experiment::CHECKPOINT);
            if ck.exists() && ck.with_extension("bin.prev").exists() {
                let bytes = std::fs::read(&ck).unwrap();
                std::fs::write(&ck, &bytes[..bytes.len() / 2]).unwrap();
            }
        }
        done = resume_killed(&a, after);
    }
    if !done {
        quicksand(&["resume", a.to_str().unwrap()]);
    }
    let (want, got) = (files(&whole), files(&a));
    assert_eq!(
        want.iter().map(|f| &f.0).collect::<Vec<_>>(),
        got.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, w), (_, g)) in want.iter().zip(&got) {
        assert!(
            w == g,
            "{name} differs after the kills at {kills:?} (seed {nanos})"
        );
    }
    assert!(want.iter().any(|f| f.0.ends_with(".vtu")) && want.len() > 20);
    assert_eq!(final_state(&whole), final_state(&a), "the final state");
    let log = std::fs::read_to_string(a.join("run.log")).unwrap();
    assert!(log.contains("resume: from the checkpoint"), "{log}");
}

#[test]
fn resume_refuses_what_it_cannot_continue() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("out/tests/resume-refused");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(BIN)
        .args(["resume", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no scenario.toml"), "{err}");
}
