//! The `walk` program from the outside: bad input gives one clear line and exit code 2 and
//! leaves nothing behind; a good run writes its log, report and figures.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hexapod-walk-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn walk(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_walk"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// Exit code 2, a single `walk: ...` line on stderr containing `needle`, no file written.
fn assert_refused(args: &[&str], needle: &str) {
    let dir = scratch(&args.join("_").replace(['/', '.', ' '], "-"));
    let out = walk(&dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(needle), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    assert_nothing_written(&dir, &format!("{args:?}"));
}

/// `dir` is empty (the refused run `what` left nothing), and is removed.
fn assert_nothing_written(dir: &Path, what: &str) {
    let entries: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    assert!(entries.is_empty(), "{what} left {entries:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// `walk ... | head -1`: a stdout closed before the walk prints stops nothing and panics
/// nowhere; the log and report are still written.
#[test]
fn a_closed_stdout_is_no_failure() {
    for (name, args) in [
        ("walk", &["--duration", "0.05", "--engine", "native"][..]),
        ("print-config", &["--print-config"][..]),
    ] {
        let dir = scratch(&format!("closed-stdout-{name}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_walk"))
            .args(args)
            .current_dir(&dir)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        if name == "walk" {
            assert!(dir.join("walk.mcap").is_file(), "{name}: no log");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn bad_flags_and_configs_are_refused_before_anything_is_written() {
    assert_refused(
        &["--gait", "gallop"],
        "gait.gait = \"gallop\" is not one of",
    );
    assert_refused(&["--step-time", "-2"], "step_time");
    assert_refused(&["--step-length", "1.0"], "step_length");
    assert_refused(&["--urdf", "/no/such/robot.urdf"], "/no/such/robot.urdf");
    assert_refused(&["--terrain", "lava"], "sim.terrain");
    assert_refused(
        &["--engine", "mujoco"],
        "sim.engine = \"mujoco\" is not one of: rapier, native",
    );
    assert_refused(&["--friction", "-1"], "friction");
    assert_refused(
        &["--output", "/no/such/dir/walk.mcap"],
        "/no/such/dir/walk.mcap",
    );
    assert_refused(&["--no-such-flag"], "--no-such-flag");
    assert_refused(
        &["--config", "/no/such/config.toml"],
        "/no/such/config.toml",
    );
}

/// Values that would make a walk meaningless, hang it or plan what no servo can do.
#[test]
fn meaningless_walks_are_refused_naming_the_allowed_range() {
    // Once a hang in the gait's event loop that Ctrl-C did not stop.
    assert_refused(
        &["--duration", "0.3", "--step-time", "1e308"],
        "gait: step_time = 1e308 is outside its allowed range (0, 3600]",
    );
    // Once 80 000 m/s planned and walked with exit 0.
    assert_refused(
        &["--duration", "0.3", "--step-time", "1e-6"],
        "its limit is 6.178465 rad/s (allowed: a plan within every joint's velocity limit, here \
         a step time of at least about 0.451 s",
    );
    // Once NaN and inf in the report.
    for (duration, quoted) in [("0", "0"), ("-0", "-0"), ("1e-9", "1e-9")] {
        assert_refused(
            &["--duration", duration],
            &format!("duration = {quoted} s is not allowed: the allowed range is [0.001, 2000] s"),
        );
    }
}

#[test]
fn a_toml_error_is_one_line_with_its_place() {
    let dir = scratch("toml-one-line");
    let config = dir.join("bad.toml");
    std::fs::write(&config, "[sim]\ntime_step = \"a\"\n").unwrap();
    let out = walk(&dir, &["--config", config.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        format!(
            "walk: config {}: line 2, column 13: invalid type: string \"a\", expected f64",
            config.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unknown_key_in_the_config_file_is_named() {
    let dir = scratch("unknown-key");
    let config = dir.join("bad.toml");
    std::fs::write(&config, "duration = 1.0\nspeed = 3\n").unwrap();
    let out = walk(&dir, &["--config", config.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("unknown field `speed`"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn print_config_shows_the_effective_configuration() {
    let dir = scratch("print-config");
    let out = walk(
        &dir,
        &[
            "--print-config",
            "--duration",
            "3.5",
            "--gait",
            "wave",
            "--settle-time",
            "0.25",
            "--feedforward-feet",
            "down-in-stance",
        ],
    );
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    let config = hexapod_sim::app::run::RunConfig::from_toml(&text).unwrap();
    assert_eq!(config.duration, 3.5);
    assert_eq!(config.gait.gait, "wave");
    assert_eq!(config.settle_time, 0.25);
    assert_eq!(config.feedforward_feet, "down-in-stance");
    std::fs::remove_dir_all(&dir).unwrap();
    assert_refused(
        &["--print-config", "--feedforward-feet", "all"],
        "feedforward_feet = \"all\" is not one of: down, down-in-stance",
    );
}

#[test]
fn a_run_writes_its_log_report_and_figures_and_never_half_overwrites() {
    let dir = scratch("run");
    // An existing log survives a refused run untouched.
    std::fs::write(dir.join("walk.mcap"), b"an older log").unwrap();
    let out = walk(&dir, &["--gait", "gallop"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        std::fs::read(dir.join("walk.mcap")).unwrap(),
        b"an older log"
    );

    let out = walk(&dir, &["--duration", "0.3"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let log = std::fs::read(dir.join("walk.mcap")).unwrap();
    assert!(log.starts_with(b"\x89MCAP0\r\n"), "not an MCAP file");
    assert!(log.ends_with(b"\x89MCAP0\r\n"), "the log is not finished");
    assert!(!dir.join("walk.mcap.partial").exists());
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("walk-report/report.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(report["steps"], 300);
    assert_eq!(report["engine"], "rapier");
    assert!(dir.join("walk-report/report.md").exists());
    let figures = std::fs::read_dir(dir.join("walk-plots")).unwrap().count();
    assert_eq!(figures, 6);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_diverging_walk_exits_1_with_its_log_and_report_written() {
    let dir = scratch("diverge");
    // Frictionless steep slope: the robot slides away faster and faster.
    let out = walk(
        &dir,
        &[
            "--terrain",
            "slope",
            "--slope",
            "0.5",
            "--friction",
            "0",
            "--duration",
            "10",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("simulation diverged at step"), "{stderr}");
    let log = std::fs::read(dir.join("walk.mcap")).unwrap();
    assert!(log.ends_with(b"\x89MCAP0\r\n"), "the log is not finished");
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("walk-report/report.json")).unwrap(),
    )
    .unwrap();
    assert!(report["error"].as_str().unwrap().contains("diverged"));
    assert!(report["steps"].as_u64().unwrap() < 10_000);
    // The legs cannot take up a 0.5 rad slope: the walk says it plans for level ground.
    assert_eq!(report["events"][0]["kind"], "level-plan");
    assert!(
        report["events"][0]["description"]
            .as_str()
            .unwrap()
            .contains("the legs cannot take up this ground"),
        "{}",
        report["events"][0]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_native_engine_writes_the_same_log_report_and_figures() {
    let dir = scratch("native");
    let out = walk(&dir, &["--duration", "0.3", "--engine", "native"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("on the native engine"), "{stdout}");
    let log = std::fs::read(dir.join("walk.mcap")).unwrap();
    assert!(log.ends_with(b"\x89MCAP0\r\n"), "the log is not finished");
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("walk-report/report.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(report["engine"], "native");
    assert_eq!(report["steps"], 300);
    let markdown = std::fs::read_to_string(dir.join("walk-report/report.md")).unwrap();
    assert!(markdown.contains("on the native engine"), "{markdown}");
    assert_eq!(
        std::fs::read_dir(dir.join("walk-plots")).unwrap().count(),
        6
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pushes_and_a_payload_from_the_command_line_reach_the_report() {
    assert_refused(&["--push", "1,2"], "5, T,DURATION,FX,FY,FZ");
    assert_refused(&["--push", "1,-0.1,0,5,0"], "push duration = -0.1 s");
    assert_refused(&["--payload", "-1"], "payload mass (kg) = -1");
    let dir = scratch("push");
    let out = walk(
        &dir,
        &[
            "--duration",
            "0.4",
            "--engine",
            "native",
            "--push",
            "0.1,0.1,0,20,0",
            "--payload",
            "0.3",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("walk-report/report.json")).unwrap(),
    )
    .unwrap();
    let push = &report["pushes"][0];
    assert_eq!(push["time"], 0.1);
    assert_eq!(push["force"][1], 20.0);
    assert_eq!(push["body"], "base_link");
    let weight = report["weight"].as_f64().unwrap();
    let plain = hexapod_kin::Robot::phantomx().total_mass() * 9.81;
    assert!((weight - plain - 0.3 * 9.81).abs() < 1e-9, "{weight}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A config file with `text`, in a directory of its own (not the one the walk runs in).
fn config_file(name: &str, text: &str) -> PathBuf {
    let path = scratch(&format!("config-{name}")).join("walk.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Output paths are checked before the walk: once each of these exited 1 after writing part
/// of the output.
#[test]
fn output_paths_that_cannot_be_written_are_refused_before_the_walk() {
    let a_file = env!("CARGO_BIN_EXE_walk");
    let temp = std::env::temp_dir();
    let temp = temp.to_str().unwrap();
    for (flag, path, needle) in [
        ("--report", a_file, "is a file: it must be a directory"),
        ("--plots", a_file, "is a file: it must be a directory"),
        // /proc refuses new files even to root, which permission bits would not tell.
        (
            "--plots",
            "/proc/self/walk-plots",
            "output.plots = \"/proc/self/walk-plots\" cannot be written",
        ),
        ("--output", temp, "is a directory: the log is a file"),
        (
            "--output",
            "walk-report",
            "output.report = \"walk-report\" is the log's path too",
        ),
    ] {
        assert_refused(&["--duration", "0.05", flag, path], needle);
    }
    for (name, text, needle) in [
        (
            "empty-log",
            "[output]\nlog = \"\"\n",
            "output.log = \"\" is empty",
        ),
        (
            "nan-rate",
            "[output]\nlog_rate = nan\n",
            "output.log_rate = NaN Hz is not allowed: a rate is a finite number > 0",
        ),
    ] {
        let config = config_file(name, text);
        assert_refused(
            &["--duration", "0.05", "--config", config.to_str().unwrap()],
            needle,
        );
        std::fs::remove_dir_all(config.parent().unwrap()).unwrap();
    }
}

#[test]
fn print_config_prints_only_a_configuration_that_runs() {
    assert_refused(
        &["--print-config", "--time-step", "-1"],
        "time_step = -1 is outside the allowed range",
    );
    assert_refused(
        &["--print-config", "--duration", "nan"],
        "duration = NaN s is not allowed",
    );
}

/// Spawns `walk args` in `dir` and waits until its log's `.partial` file exists.
fn spawn_walking(dir: &Path, args: &[&str]) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_walk"))
        .args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let partial = dir.join("walk.mcap.partial");
    let started = std::time::Instant::now();
    while !partial.exists() {
        assert!(started.elapsed().as_secs() < 60, "no log started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

/// Sends SIGTERM to `child` (with the system's `kill`, as a service manager would).
fn terminate(child: &std::process::Child) {
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// The log at `path` is a finished MCAP file.
fn assert_finished_log(path: &Path) {
    let log = std::fs::read(path).unwrap();
    assert!(log.starts_with(b"\x89MCAP0\r\n"), "not an MCAP file");
    assert!(log.ends_with(b"\x89MCAP0\r\n"), "the log is not finished");
}

/// SIGTERM (a service manager, `timeout`, a cluster's scheduler) stops a walk as Ctrl-C
/// does: once it killed the walk with no report and an unfinished log.
#[test]
fn sigterm_finishes_the_log_and_report() {
    let dir = scratch("sigterm");
    let child = spawn_walking(&dir, &["--duration", "60"]);
    terminate(&child);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("stopped by a signal"), "{stderr}");
    assert_finished_log(&dir.join("walk.mcap"));
    let report = std::fs::read_to_string(dir.join("walk-report/report.json")).unwrap();
    assert!(report.contains("\"interrupted\": true"), "{report}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A second walk on the same output is refused while the first writes it: once the two
/// corrupted the log and one failed with "No such file or directory".
#[test]
fn a_log_being_written_by_another_walk_is_refused() {
    let dir = scratch("concurrent");
    let first = spawn_walking(&dir, &["--duration", "60"]);
    let second = walk(&dir, &["--duration", "0.05"]);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("log walk.mcap.partial: being written by another walk now"),
        "{stderr}"
    );
    terminate(&first);
    let out = first.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    assert_finished_log(&dir.join("walk.mcap"));
    // Once the first has finished, the output is free again.
    let third = walk(&dir, &["--duration", "0.05", "--engine", "native"]);
    assert_eq!(third.status.code(), Some(0));
    assert_finished_log(&dir.join("walk.mcap"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `walk args` in `dir` from a shell that ran `limits` first (`ulimit ...`).
fn walk_limited(dir: &Path, limits: &str, args: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!(
            "{limits} && exec {} {args}",
            env!("CARGO_BIN_EXE_walk")
        ))
        .current_dir(dir)
        .output()
        .unwrap()
}

/// A full disk names the OS error (once only "the log stopped on a write error (below)").
#[test]
fn a_full_disk_names_the_os_error() {
    let dir = scratch("full-disk");
    // At most 300 blocks of 1 KiB a file; SIGXFSZ ignored, as a Python parent has it.
    let out = walk_limited(
        &dir,
        "ulimit -f 300 && trap '' XFSZ",
        "--duration 3 --engine native",
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        "walk: the log stopped the walk: log walk.mcap.partial: write failed: File too large \
         (os error 27)"
    );
    let report = std::fs::read_to_string(dir.join("walk-report/report.json")).unwrap();
    assert!(report.contains("File too large (os error 27)"), "{report}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Under a memory limit a walk too long to record is refused before it starts: once the
/// up-front reservation of its samples aborted the program.
#[test]
fn a_walk_that_does_not_fit_in_memory_is_refused() {
    let dir = scratch("memory-limit");
    let out = walk_limited(&dir, "ulimit -v 2097152", "--duration 1999");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("walk: the walk's 1999000 samples need "),
        "{stderr}"
    );
    assert!(
        stderr.contains("MB of memory, which the system refused"),
        "{stderr}"
    );
    assert_nothing_written(&dir, "walk --duration 1999");
}

#[test]
fn faults_from_the_command_line_reach_the_report_and_the_log() {
    assert_refused(&["--fault", "3,7,femur,limp"], "the legs are 1 to 6");
    assert_refused(&["--fault", "3,2,femur"], "T,LEG,JOINT,KIND");
    assert_refused(&["--detection", "psychic"], "not one of: delay, tracking");
    let dir = scratch("fault");
    let out = walk(
        &dir,
        &[
            "--duration",
            "1",
            "--engine",
            "native",
            "--fault",
            "0.2,2,femur,limp",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("0.200 s: fault: leg 2 (LM) femur limp"),
        "{stdout}"
    );
    assert!(
        stdout.contains("re-planned on legs 1, 3, 4, 5, 6"),
        "{stdout}"
    );
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("walk-report/report.json")).unwrap(),
    )
    .unwrap();
    let kinds: Vec<&str> = report["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["fault", "detected", "replanned"]);
    assert_eq!(
        report["events"][2]["working"],
        serde_json::json!([1, 3, 4, 5, 6])
    );
    // The log holds them on /events as Foxglove's Log messages, at their times.
    let bytes = std::fs::read(dir.join("walk.mcap")).unwrap();
    let mut events = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic == "/events" {
            assert_eq!(
                message.channel.schema.as_ref().unwrap().name,
                "foxglove.Log"
            );
            let log = <foxglove::messages::Log as prost::Message>::decode(&message.data[..]);
            events.push((message.log_time, log.unwrap().level));
        }
    }
    assert_eq!(
        events,
        [(200_000_000, 3), (300_000_000, 2), (300_000_000, 2)]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The CSV at `path`: its header and rows, split at commas (the sweep's tests quote nothing).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(String::from).collect());
    let header = lines.next().expect("a header");
    (header, lines.collect())
}

/// The PNG at `path` is one (its signature and header).
fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{}",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR", "{}", path.display());
}

#[test]
fn a_sweep_writes_a_row_per_run_and_its_plots() {
    let dir = scratch("sweep-grid");
    let out = walk(
        &dir,
        &[
            "sweep",
            "--engine",
            "native",
            "--duration",
            "1",
            "--param",
            "step_height=0.02:0.03:2",
            "--param",
            "step_time=1.5:2:2",
            "--out",
            "grid.csv",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("sweep: 4 runs"), "{stdout}");
    let (header, rows) = read_csv(&dir.join("grid.csv"));
    assert_eq!(&header[..3], ["step_height", "step_time", "status"]);
    assert_eq!(header.last().unwrap(), "error");
    for column in [
        "distance",
        "mean_speed",
        "peak_torque_over_stall",
        "energy",
        "stability_margin",
        "stance_sum_ratio",
        "slip_speed",
    ] {
        assert!(header.iter().any(|h| h == column), "{column}: {header:?}");
    }
    let points: Vec<(&str, &str)> = rows.iter().map(|r| (&r[0][..], &r[1][..])).collect();
    assert_eq!(
        points,
        [
            ("0.02", "1.5"),
            ("0.02", "2"),
            ("0.03", "1.5"),
            ("0.03", "2")
        ]
    );
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        assert_eq!(row[2], "ok", "{row:?}");
        assert_eq!(row[column("steps")], "1000", "{row:?}");
        assert_eq!(row[column("simulated_time")], "1", "{row:?}");
        assert_eq!(row[column("error")], "", "{row:?}");
        for (name, value) in header.iter().zip(row).skip(3).take(header.len() - 4) {
            let x: f64 = value
                .parse()
                .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
            assert!(x.is_finite(), "{name} = {value}");
        }
        assert!(
            row[column("distance")].parse::<f64>().unwrap() > 0.001,
            "{row:?}"
        );
        assert!(
            row[column("energy")].parse::<f64>().unwrap() > 0.0,
            "{row:?}"
        );
    }
    // A faster step walks farther in the same time.
    let distance = |i: usize| rows[i][column("distance")].parse::<f64>().unwrap();
    assert!(distance(0) > distance(1), "{rows:?}");
    for plot in ["vs_step_height", "vs_step_time", "distance_vs_energy"] {
        assert_png(&dir.join("grid-plots").join(format!("{plot}.png")));
    }
    assert_eq!(
        std::fs::read_dir(dir.join("grid-plots")).unwrap().count(),
        3
    );
    // No log or report: only the CSV and its plots.
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    entries.sort();
    assert_eq!(entries, ["grid-plots", "grid.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sweep_of_random_points_and_lists_with_a_config_and_a_diverging_walk() {
    let dir = scratch("sweep-random");
    let config = dir.join("base.toml");
    std::fs::write(&config, "duration = 0.5\n[sim]\nengine = \"native\"\n").unwrap();
    let sweep = |more: &[&str]| {
        let mut args = vec![
            "sweep",
            "--config",
            config.to_str().unwrap(),
            "--samples",
            "3",
            "--seed",
            "5",
            "--param",
            "friction=0.5:1",
            "--param",
            "gait=tripod,ripple",
        ];
        args.extend_from_slice(more);
        walk(&dir, &args)
    };
    let out = sweep(&["--plots", "figures"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = read_csv(&dir.join("sweep.csv"));
    assert_eq!(&header[..3], ["friction", "gait", "status"]);
    assert_eq!(rows.len(), 3);
    for row in &rows {
        let friction: f64 = row[0].parse().unwrap();
        assert!((0.5..=1.0).contains(&friction), "{row:?}");
        assert!(["tripod", "ripple"].contains(&&row[1][..]), "{row:?}");
        assert_eq!(row[3], "500", "the config's duration: {row:?}");
    }
    assert_png(&dir.join("figures/vs_gait.png"));
    assert_png(&dir.join("figures/distance_vs_energy.png"));
    // The same seed, the same points.
    let first = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let again = sweep(&["--out", "again.csv"]);
    assert_eq!(again.status.code(), Some(0));
    let again = std::fs::read_to_string(dir.join("again.csv")).unwrap();
    let points = |text: &str| -> Vec<String> {
        text.lines()
            .map(|l| l.split(',').take(2).collect::<Vec<_>>().join(","))
            .collect()
    };
    assert_eq!(points(&first), points(&again));

    // A frictionless steep slope diverges: a row with its error, not a failed sweep.
    let out = walk(
        &dir,
        &[
            "sweep",
            "--engine",
            "native",
            "--duration",
            "6",
            "--terrain",
            "slope",
            "--slope",
            "0.5",
            "--param",
            "friction=0,0.8",
            "--out",
            "slope.csv",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("1 ok, 1 failed"), "{stdout}");
    let text = std::fs::read_to_string(dir.join("slope.csv")).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert!(
        rows[1].starts_with("0,failed,,") && rows[1].contains("simulation diverged at step"),
        "{}",
        rows[1]
    );
    assert!(rows[2].starts_with("0.8,ok,6000,"), "{}", rows[2]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every bad `--param` (and sweep flag) is one line, exit code 2, and nothing written, before
/// any walk runs.
#[test]
fn bad_sweeps_are_refused_before_anything_is_written() {
    let sweep = |extra: &[&'static str], needle: &str| {
        let mut args = vec!["sweep", "--engine", "native", "--duration", "1"];
        args.extend_from_slice(extra);
        assert_refused(&args, needle);
    };
    sweep(
        &["--param", "speed=1:2:3"],
        "--param 'speed=1:2:3': unknown setting 'speed': allowed are duration, settle_time, \
         feedforward, feedforward_feet, seed, payload, gait, step_length,",
    );
    sweep(
        &["--param", "step_height=0.01:0.05"],
        "a grid needs the number of values",
    );
    sweep(&["--param", "step_height=0.01:0.05:5:1"], "is not a range");
    sweep(
        &["--param", "step_height=0.01:0.05:0"],
        "0 values: N must be at least 1",
    );
    sweep(
        &["--param", "step_height=0.01:0.05:-2"],
        "is not a whole number >= 1",
    );
    sweep(
        &["--param", "step_height=0.05:0.01:3"],
        "the range's low end 0.05 is above its high end 0.01",
    );
    sweep(
        &["--param", "step_height=0.01:abc:3"],
        "'abc' is not a number",
    );
    sweep(&["--param", "step_height=0.01,x"], "'x' is not a number");
    sweep(
        &["--param", "step_height=nan"],
        "'nan' is not a finite number",
    );
    sweep(&["--param", "step_height"], "is not NAME=VALUES");
    sweep(
        &["--param", "step_height=0.02", "--param", "step-height=0.03"],
        "--param step_height is given twice",
    );
    sweep(&["--samples", "3"], "nothing to sweep: give --param NAME=");
    sweep(&[], "nothing to sweep");
    sweep(
        &["--samples", "0", "--param", "friction=0.5:1"],
        "--samples 0",
    );
    sweep(
        &["--seed", "3", "--param", "friction=0.5"],
        "--seed seeds the random points",
    );
    sweep(&["--param", "gait=0:1:2"], "gait takes names, not a range");
    sweep(
        &["--param", "gait=tripod,gallop"],
        "sweep point gait=gallop: gait.gait = \"gallop\" is not one of: tripod, ripple, wave, \
         tetrapod",
    );
    // Out of the setting's range, as the walk's own checks say.
    sweep(
        &["--param", "friction=-1:1:3"],
        "sweep point friction=-1: friction = -1 is outside the allowed range",
    );
    sweep(
        &[
            "--param",
            "step_height=0.02",
            "--param",
            "step_time=0.1:2:2",
        ],
        "sweep point step_height=0.02, step_time=0.1: gait: ",
    );
    sweep(
        &["--param", "duration=0:2:3"],
        "duration = 0 s is not allowed",
    );
    sweep(&["--param", "payload=-1,0"], "payload mass (kg) = -1");
    sweep(&["--param", "samples=10.5"], "samples takes whole numbers");
    sweep(
        &["--param", "friction=0.5", "--out", "/no/such/dir/sweep.csv"],
        "--out /no/such/dir/sweep.csv: is in no existing directory",
    );
    sweep(
        &["--param", "friction=0.5", "--no-such-flag"],
        "--no-such-flag' found (walk sweep --help lists the flags)",
    );
    // The walk's own flags go after `sweep`.
    assert_refused(
        &["--duration", "1", "sweep", "--param", "friction=0.5"],
        "sweep",
    );
}

/// The long flags that `text` (a help page) lists: the `--name` of each option line, not
/// the flags its help text mentions.
fn help_flags(text: &str) -> std::collections::BTreeSet<String> {
    text.lines()
        .map(str::trim_start)
        .filter(|line| line.starts_with('-'))
        .flat_map(|line| {
            line.split_whitespace()
                .take_while(|word| word.starts_with('-'))
                .filter_map(|word| word.trim_end_matches(',').strip_prefix("--"))
                .map(String::from)
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn every_flag_of_walk_is_a_setting_of_the_table_and_every_setting_s_flag_exists() {
    use hexapod_sim::app::settings::SETTINGS;
    let dir = scratch("help-flags");
    let out = walk(&dir, &["--help"]);
    assert_eq!(out.status.code(), Some(0));
    let flags = help_flags(&String::from_utf8(out.stdout).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
    // What `walk` does besides setting the walk: its modes, the live view, the config file.
    let not_settings = [
        "config",
        "help",
        "live",
        "live-port",
        "print-config",
        "real-time",
        "statics",
        "version",
    ];
    let tabled: std::collections::BTreeSet<String> = SETTINGS
        .iter()
        .filter_map(|s| s.flag)
        .map(String::from)
        .collect();
    let untabled: Vec<&String> = flags
        .iter()
        .filter(|f| !tabled.contains(*f) && !not_settings.contains(&f.as_str()))
        .collect();
    assert!(
        untabled.is_empty(),
        "walk's flags missing from SETTINGS: {untabled:?}"
    );
    let missing: Vec<&String> = tabled.iter().filter(|f| !flags.contains(*f)).collect();
    assert!(
        missing.is_empty(),
        "SETTINGS' flags walk does not have: {missing:?}"
    );
}

/// The built-in URDF edited by `edit`, written where the refused runs' scratch directories
/// are not; its path.
fn edited_robot(name: &str, edit: impl FnOnce(&str) -> String) -> String {
    let dir = std::env::temp_dir().join(format!("hexapod-walk-cli-robots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.urdf"));
    let text = include_str!("../../../assets/phantomx.urdf");
    std::fs::write(&path, edit(text)).unwrap();
    path.display().to_string()
}

/// `text` without the first span from `start` through the first `end` after it.
fn without(text: &str, start: &str, end: &str) -> String {
    let from = text.find(start).unwrap();
    let to = from + text[from..].find(end).unwrap() + end.len();
    format!("{}{}", &text[..from], &text[to..])
}

/// Every robot that is not a hexapod this toolkit reads is refused by `walk` and by `walk
/// inspect` in one line that names the element, with exit 2 and nothing written.
#[test]
fn robots_that_are_not_hexapods_are_refused_in_one_line() {
    let five_legs = edited_robot("five_legs", |t| {
        let from = t.find("<!-- ===== leg 6").unwrap();
        format!("{}</robot>\n", &t[..from])
    });
    let four_joints = edited_robot("four_joints", |t| {
        t.replace(
            r#"<joint name="leg1_foot_joint" type="fixed">"#,
            r#"<joint name="leg1_foot_joint" type="revolute"><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        )
    });
    let prismatic = edited_robot("prismatic", |t| {
        t.replace(
            r#"<joint name="leg2_tibia_joint" type="revolute">"#,
            r#"<joint name="leg2_tibia_joint" type="prismatic">"#,
        )
    });
    let no_foot = edited_robot("no_foot", |t| {
        let t = without(t, r#"<joint name="leg1_foot_joint""#, "</link>");
        let at = t.find(r#"<link name="leg1_tibia">"#).unwrap();
        let tail = without(&t[at..], "<collision>", "</collision>");
        format!("{}{tail}", &t[..at])
    });
    let inertia = edited_robot("inertia", |t| {
        t.replacen(r#"izz="2.10833e-04""#, r#"izz="9e-04""#, 1)
    });
    for (path, needle) in [
        (&five_legs, "has 5 chains of moving joints"),
        (
            &four_joints,
            "starts at URDF joint 'leg1_coxa_joint' has 4 moving joints",
        ),
        (
            &prismatic,
            "URDF joint 'leg2_tibia_joint' is prismatic, it must be revolute",
        ),
        (
            &no_foot,
            "leg 1 (LF): no foot found on its last link 'leg1_tibia'",
        ),
        (&inertia, "triangle inequality"),
    ] {
        assert_refused(&["--urdf", path], needle);
        assert_refused(&["inspect", path], needle);
    }
    // What the message offers repairs it.
    let dir = scratch("repaired");
    let out = walk(&dir, &["inspect", &inertia, "--balance-inertia"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("mass repairs:\n  link 'leg1_tibia'"),
        "{stdout}"
    );
    let out = walk(&dir, &["inspect", &no_foot, "--foot-offset", "0.14,0,0"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `walk inspect` on a corpus robot names its body and six legs in order, with the foot
/// of each and how it was found.
#[test]
fn inspect_prints_the_robot_as_read() {
    let dir = scratch("inspect");
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/robots/pxmark4/pxmark4.urdf"
    );
    let out = walk(&dir, &["inspect", urdf]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("body link 'pxmark4/base_link'"), "{stdout}");
    let order: Vec<usize> = [
        "left_front",
        "left_middle",
        "left_back",
        "right_back",
        "right_middle",
        "right_front",
    ]
    .iter()
    .map(|leg| stdout.find(&format!("coxa  joint '{leg}_coxa'")).unwrap())
    .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{stdout}");
    assert!(
        stdout.contains("fixed frame 'pxmark4/left_front_foot_link'"),
        "{stdout}"
    );
    assert!(
        stdout.contains("walk: tripod gait, step length"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
