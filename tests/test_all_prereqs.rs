//! `vcan-scripts/check-prereqs`, which `test-all` runs first, against fake machines: a PATH
//! holding only the commands a case gives it (stubs, plus the few base tools the script itself
//! uses), a fake `id` for root or not, a fake `modinfo` for a kernel with CAN, fake `apt-get`
//! and `dpkg` for Debian. Nothing is installed and no guest boots.

use std::collections::BTreeSet;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Everything the QEMU path needs, as (command, Debian package).
const QEMU_PATH: &[(&str, &str)] = &[
    ("python3", "python3"),
    ("flock", "util-linux"),
    ("chromium", "chromium"),
    ("systemd-analyze", "systemd"),
    ("man", "man-db"),
    ("logrotate", "logrotate"),
    ("groff", "groff-base"),
    ("promtool", "prometheus"),
    ("script", "bsdutils"),
    ("ip", "iproute2"),
    ("tmux", "tmux"),
    ("candump", "can-utils"),
    ("cansend", "can-utils"),
    ("cangen", "can-utils"),
    ("canplayer", "can-utils"),
    ("cansniffer", "can-utils"),
    ("canbusload", "can-utils"),
    ("cangw", "can-utils"),
    ("qemu-system-x86_64", "qemu-system-x86"),
    ("busybox", "busybox-static"),
    ("cpio", "cpio"),
    ("depmod", "kmod"),
    ("xz", "xz-utils"),
    ("ldd", "libc-bin"),
    ("readelf", "binutils"),
];

struct Machine {
    dir: PathBuf,
    bin: PathBuf,
    env: Vec<(String, String)>,
}

fn real(cmd: &str) -> PathBuf {
    std::env::var_os("PATH")
        .into_iter()
        .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .map(|d| d.join(cmd))
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("{cmd} not found on this host"))
}

impl Machine {
    /// A machine with bash and the base tools the script uses, `id` saying `uid`, and nothing
    /// else.
    fn new(tag: &str, uid: u32) -> Machine {
        let dir = std::env::temp_dir().join(format!("adins-prereqs-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let bin = dir.join("bin");
        std::fs::create_dir_all(&bin).unwrap();
        for base in ["bash", "dirname", "sed", "cat", "head", "cut"] {
            std::os::unix::fs::symlink(real(base), bin.join(base)).unwrap();
        }
        let m = Machine {
            dir,
            bin,
            env: vec![],
        };
        m.stub("id", &format!("[ \"$1\" = -u ] && echo {uid}"));
        m
    }

    fn stub(&self, cmd: &str, body: &str) {
        let p = self.bin.join(cmd);
        std::fs::write(&p, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }

    /// Commands that exist and succeed. `ldd` exits 1 ("not a dynamic executable"), so the
    /// busybox stub counts as static.
    fn have(&self, cmds: &[&str]) {
        for c in cmds {
            self.stub(c, if *c == "ldd" { "exit 1" } else { "exit 0" });
        }
    }

    fn have_all_but(&self, absent: &[&str]) {
        let cmds: Vec<&str> = QEMU_PATH
            .iter()
            .map(|(c, _)| *c)
            .chain(["cargo"])
            .filter(|c| !absent.contains(c))
            .collect();
        self.have(&cmds);
    }

    fn debian(&self) {
        self.stub("dpkg", "exit 0");
        self.stub(
            "apt-get",
            "echo \"apt-get $*\" >>\"$(dirname \"$0\")/../apt.log\"",
        );
    }

    fn env(&mut self, k: &str, v: &str) {
        self.env.push((k.into(), v.into()));
    }

    fn run(&self, args: &[&str]) -> (i32, String) {
        let out = Command::new(self.bin.join("bash"))
            .arg(Path::new(ROOT).join("vcan-scripts/check-prereqs"))
            .args(args)
            .env_clear()
            .env("PATH", &self.bin)
            .envs(self.env.iter().map(|(k, v)| (k, v)))
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        (out.status.code().expect("exited"), text)
    }
}

impl Drop for Machine {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The packages of the single `sudo apt-get install` line (panics unless exactly one).
fn install_line(text: &str) -> BTreeSet<String> {
    let lines: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("sudo apt-get install "))
        .collect();
    assert_eq!(lines.len(), 1, "not exactly one install command:\n{text}");
    lines[0].split_whitespace().map(str::to_string).collect()
}

fn set(items: &[&str]) -> BTreeSet<String> {
    items.iter().map(|s| s.to_string()).collect()
}

#[test]
fn a_bare_debian_machine_gets_one_install_command_for_everything() {
    let mut m = Machine::new("bare", 1000);
    m.debian();
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 1, "{text}");
    let mut want: BTreeSet<String> = QEMU_PATH.iter().map(|(_, p)| p.to_string()).collect();
    // python3 is missing, so its venv module is too (a separate Debian package).
    want.insert("python3-venv".into());
    assert_eq!(install_line(&text), want, "{text}");
    // cargo is not an apt package: rustup, with the version Cargo.toml needs.
    assert!(
        text.contains("missing: cargo: install a Rust toolchain ≥ 1."),
        "{text}"
    );
    assert!(text.contains("rustup"), "{text}");
    assert!(
        text.contains("in a QEMU guest (ADINS_VCAN_QEMU=1)"),
        "{text}"
    );
}

#[test]
fn only_what_is_missing_is_named() {
    let mut m = Machine::new("some", 1000);
    m.debian();
    m.have_all_but(&["qemu-system-x86_64", "cpio", "candump"]);
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 1, "{text}");
    assert_eq!(
        install_line(&text),
        set(&["qemu-system-x86", "cpio", "can-utils"])
    );
    assert!(
        text.contains("missing: candump, qemu-system-x86_64, cpio"),
        "{text}"
    );
    assert!(!text.contains("cargo"), "{text}");
}

#[test]
fn a_dynamic_busybox_needs_busybox_static() {
    let mut m = Machine::new("busybox", 1000);
    m.debian();
    m.have_all_but(&[]);
    m.stub("ldd", "exit 0"); // ldd lists libraries: a dynamic executable
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 1, "{text}");
    assert_eq!(install_line(&text), set(&["busybox-static"]));
    assert!(text.contains("this one is dynamic"), "{text}");
}

#[test]
fn optional_tools_are_offered_but_do_not_fail() {
    let mut m = Machine::new("optional", 1000);
    m.debian();
    m.have_all_but(&["readelf"]);
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 0, "{text}");
    assert_eq!(install_line(&text), set(&["binutils"]));
    assert!(text.contains("optional, not installed: readelf"), "{text}");
    assert!(text.contains("prerequisites: ok"), "{text}");
}

#[test]
fn everything_present_is_ok() {
    let mut m = Machine::new("all", 1000);
    m.debian();
    m.have_all_but(&[]);
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("prerequisites: ok"), "{text}");
    assert!(!text.contains("apt-get install"), "{text}");
}

#[test]
fn a_system_without_apt_is_told_what_it_needs_instead() {
    let mut m = Machine::new("noapt", 1000);
    m.have_all_but(&["cpio", "cangw"]);
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("not a Debian/Ubuntu system"), "{text}");
    assert!(text.contains("kernel has CAN"), "{text}");
    assert!(
        text.contains(
            "equivalents of these Debian packages with your package manager: can-utils cpio"
        ),
        "{text}"
    );
    assert!(!text.contains("sudo apt-get"), "{text}");
}

#[test]
fn a_user_on_a_kernel_with_can_is_told_how_to_run_it_directly() {
    let mut m = Machine::new("can", 1000);
    m.debian();
    // The direct path needs no QEMU: none of the guest's tools are asked for.
    m.have(&[
        "cargo",
        "python3",
        "flock",
        "chromium",
        "systemd-analyze",
        "man",
        "logrotate",
        "groff",
        "promtool",
        "script",
        "ip",
        "tmux",
        "candump",
        "cansend",
        "cangen",
        "canplayer",
        "cansniffer",
        "canbusload",
        "cangw",
    ]);
    m.stub("modinfo", "[ \"$1\" = vcan ]");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("vcan suite: directly on this kernel"),
        "{text}"
    );
    assert!(
        text.contains("sudo -E env \"PATH=$PATH\" ./vcan-scripts/test-all"),
        "{text}"
    );
    assert!(
        text.contains("ADINS_VCAN_QEMU=1 ./vcan-scripts/test-all"),
        "{text}"
    );
    assert!(!text.contains("apt-get install"), "{text}");

    // Asking for the guest explicitly is not refused (and then needs the guest's tools).
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&[]);
    assert_eq!(code, 1, "{text}");
    assert!(install_line(&text).contains("qemu-system-x86"), "{text}");
}

#[test]
fn root_installs_what_is_missing_with_one_apt_get_and_checks_again() {
    let mut m = Machine::new("root", 0);
    m.have_all_but(&["cpio", "xz"]);
    m.stub("dpkg", "exit 0");
    // This apt-get "installs" by creating the commands its packages provide.
    m.stub(
        "apt-get",
        &format!(
            "d=\"$(dirname \"$0\")\"; echo \"apt-get $*\" >>\"$d/../apt.log\"\n\
             for a; do case \"$a\" in cpio) t=cpio;; xz-utils) t=xz;; *) continue;; esac\n\
             printf '#!/bin/sh\\nexit 0\\n' >\"$d/$t\"; {} +x \"$d/$t\"; done",
            real("chmod").display()
        ),
    );
    m.env("ADINS_VCAN_QEMU", "1");
    // Without --install, root too is only told.
    let (code, text) = m.run(&[]);
    assert_eq!(code, 1, "{text}");
    assert_eq!(install_line(&text), set(&["cpio", "xz-utils"]));
    assert!(
        !m.dir.join("apt.log").exists(),
        "apt-get ran without --install"
    );

    let (code, text) = m.run(&["--install"]);
    assert_eq!(code, 0, "{text}");
    let log = std::fs::read_to_string(m.dir.join("apt.log")).unwrap();
    assert_eq!(
        log,
        "apt-get update -qq\napt-get install -y -qq --no-install-recommends cpio xz-utils\n"
    );
    assert!(text.contains("installed"), "{text}");
}

#[test]
fn root_whose_install_does_not_provide_the_command_fails() {
    let mut m = Machine::new("rootfail", 0);
    m.have_all_but(&["cpio"]);
    m.stub("dpkg", "exit 0");
    m.stub("apt-get", "exit 0"); // "succeeds" but installs nothing
    m.env("ADINS_VCAN_QEMU", "1");
    let (code, text) = m.run(&["--install"]);
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains("still missing after the install: cpio"),
        "{text}"
    );
}

#[test]
fn under_sudo_the_invoking_users_cargo_is_used() {
    let mut m = Machine::new("sudo", 0);
    m.debian();
    m.have_all_but(&["cargo"]);
    let home = m.dir.join("home/alice");
    std::fs::create_dir_all(home.join(".cargo/bin")).unwrap();
    std::fs::create_dir_all(home.join(".rustup")).unwrap();
    let cargo = home.join(".cargo/bin/cargo");
    std::fs::write(&cargo, "#!/bin/sh\nexit 0\n").unwrap();
    std::fs::set_permissions(&cargo, std::fs::Permissions::from_mode(0o755)).unwrap();
    m.stub(
        "getent",
        &format!(
            "[ \"$1 $2\" = \"passwd alice\" ] && echo 'alice:x:1000:1000::{}:/bin/bash'",
            home.display()
        ),
    );
    m.env("ADINS_VCAN_QEMU", "1");
    // Without sudo's variables root has no cargo.
    let (code, text) = m.run(&[]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("missing: cargo"), "{text}");

    for (k, v) in [
        ("SUDO_USER", "alice"),
        ("SUDO_UID", "1000"),
        ("SUDO_GID", "1000"),
    ] {
        m.env(k, v);
    }
    let (code, text) = m.run(&[]);
    assert_eq!(code, 0, "{text}");
    let h = home.display();
    assert!(
        text.contains(&format!(
            "under sudo: using alice's Rust toolchain (CARGO_HOME={h}/.cargo \
             RUSTUP_HOME={h}/.rustup PATH={h}/.cargo/bin:…)"
        )),
        "{text}"
    );
}

#[test]
fn unknown_arguments_are_refused() {
    let m = Machine::new("args", 1000);
    let (code, text) = m.run(&["--instal"]);
    assert_eq!(code, 64, "{text}");
    assert!(text.contains("unknown argument --instal"), "{text}");
}
