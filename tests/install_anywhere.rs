//! An installed `adins` runs anywhere: the binary copied into a temporary root (what `cargo
//! install --root` does, without a second build), run from an empty working directory outside
//! the repository with `HOME` and `XDG_CONFIG_HOME` on empty directories and a cleared
//! environment, so nothing of the checkout is within reach — `sim`, `decode`, `replay` and
//! `check` work on the built-in files. Files in the search path's roots override them in order
//! ($ADINS_CONFIG, ./, $XDG_CONFIG_HOME/adins); a flag naming a missing file is an error, never
//! the built-in copy; `adins config export` writes the defaults as the repository has them and
//! refuses to overwrite; the binary holds no path of the checkout it was built from.
//!
//! `/etc/adins` is searched before the built-in files, and no variable takes it off the search
//! path: on a machine where it holds configuration, the built-in files' test runs on an exact
//! copy of them in `$ADINS_CONFIG` instead (and says so), so every check still runs.

mod common;

use common::{ADINS, ROOT, TempDir};
use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// Copying the binary holds a writable descriptor on it; a child forked by another test thread
/// meanwhile inherits it until its own exec, and executing the copy then fails with "Text file
/// busy". Copies take this lock exclusively, spawns (which return once the child has exec'd)
/// shared.
static EXEC: std::sync::RwLock<()> = std::sync::RwLock::new(());

fn spawning() -> std::sync::RwLockReadGuard<'static, ()> {
    EXEC.read()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A temporary install root, home, XDG config home and working directory.
struct Sandbox {
    dir: TempDir,
    bin: PathBuf,
    home: PathBuf,
    xdg: PathBuf,
    work: PathBuf,
    /// `$ADINS_CONFIG` for every command, when set.
    config_root: Option<OsString>,
}

impl Sandbox {
    fn new(tag: &str) -> Self {
        let dir = TempDir::new(&format!("install-{tag}"));
        let (home, xdg, work) = (dir.join("home"), dir.join("xdg"), dir.join("work"));
        for d in [&home, &xdg, &work, &dir.join("root/bin")] {
            std::fs::create_dir_all(d).unwrap();
        }
        assert!(
            !work.starts_with(ROOT),
            "the working directory must be outside the checkout"
        );
        let bin = dir.join("root/bin/adins");
        {
            let _copying = EXEC
                .write()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            std::fs::copy(ADINS, &bin).unwrap();
        }
        Sandbox {
            dir,
            bin,
            home,
            xdg,
            work,
            config_root: None,
        }
    }

    /// Where `/etc/adins` holds configuration, searched before the built-in files: the
    /// built-in files exported into a root of the sandbox's own, made `$ADINS_CONFIG` for
    /// every command, so what runs is exactly the built-in set; that root, if so.
    fn shield_from_system_config(&mut self) -> Option<PathBuf> {
        let there = ["/etc/adins/config", "/etc/adins/dbc"]
            .iter()
            .any(|p| Path::new(p).exists());
        if !there {
            return None;
        }
        let root = self.dir.join("built-in-copy");
        self.ok(&["config", "export", root.to_str().unwrap()]);
        eprintln!(
            "/etc/adins holds config/ or dbc/, searched before the built-in files: running on \
             their copy in ADINS_CONFIG={}",
            root.display()
        );
        self.config_root = Some(root.clone().into());
        Some(root)
    }

    /// The installed binary in the working directory, with only PATH, HOME and
    /// XDG_CONFIG_HOME set.
    fn cmd(&self, args: &[&str]) -> Command {
        let mut c = Command::new(&self.bin);
        c.args(args)
            .current_dir(&self.work)
            .env_clear()
            .env("PATH", "/usr/bin:/bin")
            .env("HOME", &self.home)
            .env("XDG_CONFIG_HOME", &self.xdg)
            .stdin(Stdio::null());
        if let Some(r) = &self.config_root {
            c.env("ADINS_CONFIG", r);
        }
        c
    }

    fn run(&self, args: &[&str]) -> Output {
        let _spawning = spawning();
        self.cmd(args).output().unwrap()
    }

    fn ok(&self, args: &[&str]) -> String {
        let out = self.run(args);
        assert!(
            out.status.success(),
            "adins {args:?}: {}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    }

    /// Runs and expects exit status 1 with every piece of `expect` in stderr.
    fn refused(&self, cmd: &mut Command, expect: &[&str]) {
        let out = {
            let _spawning = spawning();
            cmd.output().unwrap()
        };
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{cmd:?}: {err}");
        for e in expect {
            assert!(err.contains(e), "{cmd:?}: stderr lacks {e:?}:\n{err}");
        }
    }
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// The repository's configuration files, relative: what is built in.
fn repository_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for (tree, ext) in [("config", "toml"), ("dbc", "dbc")] {
        let mut v = Vec::new();
        files_under(&Path::new(ROOT).join(tree), &mut v);
        files.extend(
            v.into_iter()
                .filter(|p| p.extension().is_some_and(|x| x == ext))
                .map(|p| p.strip_prefix(ROOT).unwrap().to_path_buf()),
        );
    }
    files.sort();
    files
}

#[test]
fn sim_decode_replay_and_check_run_on_the_built_in_files_from_an_empty_directory() {
    let mut s = Sandbox::new("empty");
    let wants: Vec<String> = match s.shield_from_system_config() {
        None => [
            "<built-in>/config/gateway.toml: OK",
            "gateway config   <built-in>/config/gateway.toml (--config gateway: built in; not in config/gateway.toml, ",
            "nav config       <built-in>/config/nav.toml",
            "dbc              <built-in>/dbc/adc.dbc",
            "decode's DBC set <built-in>/dbc: 4 files (built in",
            "scenarios        built in: fighter, short, vcan",
        ]
        .map(String::from)
        .into(),
        Some(root) => {
            let r = root.display();
            vec![
                format!("{r}/config/gateway.toml: OK"),
                format!("gateway config   {r}/config/gateway.toml (--config gateway: $ADINS_CONFIG)"),
                format!("nav config       {r}/config/nav.toml"),
                format!("dbc              {r}/config/../dbc/adc.dbc"),
                format!("decode's DBC set {r}/dbc: 4 files ($ADINS_CONFIG)"),
                "scenarios        $ADINS_CONFIG: fighter, short, vcan".into(),
            ]
        }
    };
    let check = s.ok(&["check"]);
    for want in &wants {
        assert!(
            check.contains(want.as_str()),
            "check lacks {want:?}:\n{check}"
        );
    }
    // The user's roots are listed where the environment puts them.
    assert!(
        check.contains(&format!("{}/adins", s.xdg.display())),
        "{check}"
    );

    // The short flight through frames, its bus traffic logged.
    s.ok(&[
        "sim",
        "--scenario",
        "short",
        "-q",
        "--out",
        "sim",
        "--log",
        "bus.log",
    ]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(s.work.join("sim/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"], "short");
    assert!(summary["integrated_nmi_per_h"]["landing"].is_f64());
    let log = std::fs::read_to_string(s.work.join("bus.log")).unwrap();
    assert!(log.lines().count() > 100_000, "a short log");

    // decode: a small candump log on stdin, every frame decoded by the built-in DBC set.
    let small: String = log.lines().take(300).map(|l| format!("{l}\n")).collect();
    let spawn_guard = spawning();
    let mut child = s
        .cmd(&["decode", "--format", "json"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(spawn_guard);
    child
        .stdin
        .take()
        .unwrap()
        .write_all(small.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let frames: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(frames.len(), 300);
    assert!(
        frames
            .iter()
            .all(|f| f["message"].is_string() && f["errors"].as_array().unwrap().is_empty()),
        "a frame not decoded"
    );

    // replay: the log through the engine of the built-in gateway configuration.
    s.ok(&["replay", "bus.log", "--out", "replay"]);
    let sent = std::fs::read_to_string(s.work.join("replay/sent.log")).unwrap();
    assert!(sent.lines().count() > 1000, "replay sent {}", sent.len());
    let status: serde_json::Value =
        serde_json::from_slice(&std::fs::read(s.work.join("replay/status.json")).unwrap()).unwrap();
    assert!(status.is_object());

    // Nothing was written outside the working directory, and no configuration in it.
    for d in [&s.home, &s.xdg] {
        assert_eq!(std::fs::read_dir(d).unwrap().count(), 0, "{}", d.display());
    }
    assert!(!s.work.join("config").exists() && !s.work.join("dbc").exists());
}

#[test]
fn files_in_the_search_path_override_the_built_in_ones_in_order() {
    // All of it is found before /etc/adins, whatever that holds.
    let s = Sandbox::new("override");
    // The working directory: the defaults exported, the gateway's mode and the short
    // scenario's name changed.
    s.ok(&["config", "export", "."]);
    let edit = |path: &Path, from: &str, to: &str| {
        let text = std::fs::read_to_string(path).unwrap();
        assert!(text.contains(from), "{}: no {from:?}", path.display());
        std::fs::write(path, text.replacen(from, to, 1)).unwrap();
    };
    edit(
        &s.work.join("config/gateway.toml"),
        "\nmode = 2 ",
        "\nmode = 1 ",
    );
    edit(
        &s.work.join("config/scenarios/short.toml"),
        "name = \"short\"",
        "name = \"short-here\"",
    );
    let check = s.ok(&["check"]);
    for want in [
        "config/gateway.toml: OK",
        "clock time_tag, mode 1, complete model",
        "gateway config   config/gateway.toml (--config gateway: the working directory)",
        "dbc              config/../dbc/adc.dbc",
        "decode's DBC set dbc: 4 files (the working directory)",
        "scenarios        the working directory: fighter, short, vcan",
    ] {
        assert!(check.contains(want), "check lacks {want:?}:\n{check}");
    }
    s.ok(&["sim", "--scenario", "short", "-q", "--out", "sim"]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(s.work.join("sim/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"], "short-here");

    // $XDG_CONFIG_HOME/adins: a scenario only it has.
    let user = s.xdg.join("adins/config/scenarios");
    std::fs::create_dir_all(&user).unwrap();
    let short = std::fs::read_to_string(Path::new(ROOT).join("config/scenarios/short.toml"))
        .unwrap()
        .replacen("name = \"short\"", "name = \"mine\"", 1);
    std::fs::write(user.join("mine.toml"), &short).unwrap();
    s.ok(&["sim", "--scenario", "mine", "-q", "--out", "mine"]);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(s.work.join("mine/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"], "mine");
    let check = s.ok(&["check"]);
    assert!(
        check.contains("scenarios        the working directory: fighter, short, vcan; $XDG_CONFIG_HOME/adins: mine"),
        "{check}"
    );

    // $ADINS_CONFIG comes first: its gateway configuration (paper model) wins over ./config.
    let env_root = s.dir.join("env-root");
    s.ok(&["config", "export", env_root.to_str().unwrap()]);
    edit(
        &env_root.join("config/gateway.toml"),
        "model = \"complete\"",
        "model = \"paper\"",
    );
    let out = {
        let _spawning = spawning();
        s.cmd(&["check"])
            .env("ADINS_CONFIG", &env_root)
            .output()
            .unwrap()
    };
    assert!(out.status.success());
    let check = String::from_utf8(out.stdout).unwrap();
    let env_gw = env_root.join("config/gateway.toml");
    for want in [
        format!("{}: OK", env_gw.display()),
        "clock time_tag, mode 2, paper model".to_string(),
        format!(
            "gateway config   {} (--config gateway: $ADINS_CONFIG)",
            env_gw.display()
        ),
        format!(
            "decode's DBC set {}/dbc: 4 files ($ADINS_CONFIG)",
            env_root.display()
        ),
    ] {
        assert!(check.contains(&want), "check lacks {want:?}:\n{check}");
    }
    // A gateway configuration named on the command line, found the same way.
    let check = s.ok(&["check", "--config", "standard-429"]);
    assert!(
        check.contains("config/standard-429.toml: OK")
            && check.contains("config/../dbc/standard-429/irs.dbc"),
        "{check}"
    );
}

#[test]
fn a_flag_naming_a_missing_file_is_an_error_not_the_built_in_copy() {
    let s = Sandbox::new("missing");
    // Paths (a `/` or .toml) are taken as given: from an empty directory they are not there,
    // although the built-in tree has these very files.
    s.refused(
        &mut s.cmd(&["check", "--config", "config/gateway.toml"]),
        &["config/gateway.toml: cannot read: No such file"],
    );
    s.refused(
        &mut s.cmd(&["sim", "--scenario", "short.toml", "-q", "--out", "out"]),
        &["short.toml: cannot read: No such file"],
    );
    s.refused(
        &mut s.cmd(&[
            "replay",
            "/dev/null",
            "--config",
            "./gateway",
            "--out",
            "out",
        ]),
        &["./gateway: cannot read"],
    );
    s.refused(
        &mut s.cmd(&["decode", "--dbc", "dbc/merged/adins.dbc"]),
        &["dbc/merged/adins.dbc: cannot read"],
    );
    // A name nothing on the search path has: where it was looked for, and what there is.
    s.refused(
        &mut s.cmd(&["sim", "--scenario", "nope", "-q", "--out", "out"]),
        &[
            "no scenario named \"nope\": config/scenarios/nope.toml is in none of ./, ",
            "built in (names found: fighter, short, vcan;",
        ],
    );
    // $ADINS_CONFIG naming no directory.
    let missing = s.dir.join("no-such-dir");
    s.refused(
        s.cmd(&["check"]).env("ADINS_CONFIG", &missing),
        &[&format!(
            "ADINS_CONFIG={}: not a directory",
            missing.display()
        )],
    );
    assert!(
        !s.work.join("out").exists(),
        "output written despite the error"
    );
}

#[test]
fn config_export_writes_the_repository_files_and_refuses_to_overwrite() {
    let s = Sandbox::new("export");
    let dir = s.dir.join("exported");
    let listed = s.ok(&["config", "export", dir.to_str().unwrap()]);
    let want = repository_files();
    assert_eq!(listed.lines().count(), want.len(), "{listed}");
    let mut got = Vec::new();
    files_under(&dir, &mut got);
    let mut got: Vec<PathBuf> = got
        .into_iter()
        .map(|p| p.strip_prefix(&dir).unwrap().to_path_buf())
        .collect();
    got.sort();
    assert_eq!(got, want, "the exported tree is not the repository's");
    for rel in &want {
        assert_eq!(
            std::fs::read(dir.join(rel)).unwrap(),
            std::fs::read(Path::new(ROOT).join(rel)).unwrap(),
            "{}",
            rel.display()
        );
    }
    // Again: refused, nothing touched, until --force.
    let gw = dir.join("config/gateway.toml");
    std::fs::write(&gw, "edited").unwrap();
    s.refused(
        &mut s.cmd(&["config", "export", dir.to_str().unwrap()]),
        &[
            &format!("{} of the {} files exist", want.len(), want.len()),
            "--force",
        ],
    );
    assert_eq!(std::fs::read_to_string(&gw).unwrap(), "edited");
    s.ok(&["config", "export", "--force", dir.to_str().unwrap()]);
    assert_eq!(
        std::fs::read(&gw).unwrap(),
        std::fs::read(Path::new(ROOT).join("config/gateway.toml")).unwrap()
    );
    // A file where the directory should be.
    s.refused(
        &mut s.cmd(&["config", "export", gw.to_str().unwrap()]),
        &["not a directory"],
    );
    // No directory given: a usage error.
    assert_eq!(s.run(&["config", "export"]).status.code(), Some(2));
}

#[test]
fn the_binary_holds_no_path_of_the_checkout() {
    let bytes = std::fs::read(ADINS).unwrap();
    let root = ROOT.as_bytes();
    let at = memchr::memmem::find(&bytes, root);
    assert!(
        at.is_none(),
        "{ROOT} is in the binary at byte {}: {:?}",
        at.unwrap_or(0),
        at.map(
            |i| String::from_utf8_lossy(&bytes[i.saturating_sub(40)..i + root.len() + 40])
                .into_owned()
        )
    );
}
