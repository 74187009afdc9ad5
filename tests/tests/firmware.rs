//! Builds the firmware of `tests/firmware/` for the Cortex-M4F (QEMU mps2-an386) with each scalar
//! type and for the Cortex-M0 (QEMU microbit) with I16F16 and f32, with the measurement harness
//! and without it, for the reference mountain car, and for cart-pole and acrobot on the M4F;
//! runs them in QEMU and checks that the device makes the host's decisions on the plant, start
//! and step limit the model records: same steps, outcome and checksum, and with the harness the
//! same action sequence. Needs the
//! `thumbv7em-none-eabihf` and `thumbv6m-none-eabi` targets and `qemu-system-arm`
//! (`ci/setup.sh` installs them); without them the test fails and says so.

use friq_host::config::TrigSource;
use friq_host::deploy::{self, ScalarType};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn firmware_dir() -> PathBuf {
    root().join("tests/firmware")
}

/// A core the firmware runs on: its Rust target and QEMU machine.
#[derive(Clone, Copy)]
struct Core {
    name: &'static str,
    target: &'static str,
    machine: &'static [&'static str],
    /// The cargo profile of its builds (`tests/firmware/Cargo.toml`).
    profile: &'static str,
}

const M4F: Core = Core {
    name: "m4f",
    target: "thumbv7em-none-eabihf",
    machine: &["-M", "mps2-an386", "-cpu", "cortex-m4"],
    profile: "release",
};

const M0: Core = Core {
    name: "m0",
    target: "thumbv6m-none-eabi",
    machine: &["-M", "microbit"],
    profile: "release-m0",
};

/// One firmware build: the core, the plant's model (`reference`, `cartpole`, `acrobot`), the
/// scalar type and whether the measurement harness is in.
#[derive(Clone, Copy)]
struct Variant {
    core: Core,
    plant: &'static str,
    scalar: ScalarType,
    harness: bool,
}

impl Variant {
    /// `m4f cartpole f32 bare`; the reference plant unnamed (`m4f f32`).
    fn name(&self) -> String {
        let plant = if self.plant == "reference" {
            String::new()
        } else {
            format!("{} ", self.plant)
        };
        let bare = if self.harness { "" } else { " bare" };
        format!("{} {plant}{}{bare}", self.core.name, self.scalar.name())
    }

    /// The firmware's features: the plant (none for the reference), the scalar, the harness.
    fn features(&self) -> String {
        let mut f = Vec::new();
        if self.plant != "reference" {
            f.push(self.plant);
        }
        f.push(self.scalar.name());
        if self.harness {
            f.push("harness");
        }
        f.join(",")
    }
}

fn build(v: Variant) -> PathBuf {
    let dir = firmware_dir();
    let target_dir = dir.join("target");
    let (core, features) = (v.core, v.features());
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(&dir)
        .args([
            "build",
            "--profile",
            core.profile,
            "--quiet",
            "--no-default-features",
        ])
        .args(["--features", &features, "--target", core.target])
        .arg("--target-dir")
        .arg(&target_dir)
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("CARGO_TARGET_DIR")
        .status()
        .expect("cargo runs");
    assert!(
        status.success(),
        "building tests/firmware for `{features}` on {} failed (is the {} target installed? run `bash ci/setup.sh`)",
        core.target,
        core.target
    );
    let elf = target_dir
        .join(core.target)
        .join(core.profile)
        .join("friq-firmware");
    // Keep one ELF per build for the size report.
    let copy = target_dir.join(format!("friq-firmware-{}.elf", v.name().replace(' ', "-")));
    std::fs::copy(&elf, &copy).expect("the firmware ELF exists");
    copy
}

fn run_qemu(core: Core, elf: &Path) -> String {
    let mut child = Command::new("qemu-system-arm")
        .args(core.machine)
        .arg("-nographic")
        .args([
            "-semihosting-config",
            "enable=on,target=native",
            "-icount",
            "shift=0",
        ])
        .arg("-kernel")
        .arg(elf)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("qemu-system-arm is installed (run `bash ci/setup.sh`)");
    let began = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("qemu can be waited for") {
            break s;
        }
        if began.elapsed() > Duration::from_secs(300) {
            let _ = child.kill();
            panic!("qemu did not finish within 300 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut out = String::new();
    child
        .stdout
        .take()
        .expect("piped")
        .read_to_string(&mut out)
        .expect("utf-8 output");
    let mut err = String::new();
    let _ = child.stderr.take().expect("piped").read_to_string(&mut err);
    assert!(status.success(), "firmware failed: {status}\n{out}\n{err}");
    out
}

fn field<'a>(out: &'a str, key: &str) -> &'a str {
    out.lines()
        .find_map(|l| l.strip_prefix(key).and_then(|r| r.strip_prefix(": ")))
        .unwrap_or_else(|| panic!("no `{key}:` line in\n{out}"))
}

/// `.vector_table`, `.text`, `.rodata`, `.data` and `.bss` sizes from the ELF section headers
/// (32-bit little-endian ELF).
fn section_sizes(elf: &Path) -> [u32; 5] {
    let b = std::fs::read(elf).expect("ELF readable");
    let u16_at = |o: usize| u16::from_le_bytes([b[o], b[o + 1]]) as usize;
    let u32_at = |o: usize| u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    assert_eq!(&b[..4], b"\x7fELF");
    let shoff = u32_at(0x20) as usize;
    let shentsize = u16_at(0x2e);
    let shnum = u16_at(0x30);
    let shstrndx = u16_at(0x32);
    let strtab = u32_at(shoff + shstrndx * shentsize + 0x10) as usize;
    let mut sizes = [0; 5];
    for i in 0..shnum {
        let h = shoff + i * shentsize;
        let name_off = strtab + u32_at(h) as usize;
        let end = b[name_off..].iter().position(|&c| c == 0).unwrap_or(0);
        let name = std::str::from_utf8(&b[name_off..name_off + end]).unwrap_or("");
        let size = u32_at(h + 0x14);
        let slot = [".vector_table", ".text", ".rodata", ".data", ".bss"]
            .iter()
            .position(|&s| s == name);
        if let Some(i) = slot {
            sizes[i] += size;
        }
    }
    sizes
}

/// The variants: every scalar on the M4F and I16F16 and f32 on the M0 for the reference mountain
/// car, with and without the harness; on the M4F f32 and I16F16 for cart-pole and acrobot (and
/// cart-pole's I32F32), and their f32 without the harness. Their controllers do not fit the M0's
/// 16 KiB of RAM; `docs/firmware.md` says why the others are left out.
fn variants() -> Vec<Variant> {
    use ScalarType::{I16f16, I32f32, F32, F64};
    let v = |core, plant, scalar, harness| Variant {
        core,
        plant,
        scalar,
        harness,
    };
    let mut all = vec![
        v(M4F, "reference", F32, true),
        v(M4F, "reference", I16f16, true),
        v(M4F, "reference", I32f32, true),
        v(M4F, "reference", F64, true),
        v(M4F, "reference", F32, false),
        v(M4F, "reference", I16f16, false),
        v(M0, "reference", I16f16, true),
        v(M0, "reference", F32, true),
        v(M0, "reference", I16f16, false),
    ];
    for plant in ["cartpole", "acrobot"] {
        all.push(v(M4F, plant, F32, true));
        all.push(v(M4F, plant, I16f16, true));
        all.push(v(M4F, plant, F32, false));
    }
    all.push(v(M4F, "cartpole", I32f32, true));
    // The near-optimal controller of the `tuned` profile (issue 33), as deployed in f32.
    all.push(v(M4F, "tuned", F32, true));
    all
}

/// The host's greedy run of the model file of variant `v` on the plant, start and step limit it
/// records, with libm's trigonometry as the firmware, and the model's rule count.
fn host_run(v: Variant) -> (deploy::GreedyRun, u32) {
    let name = format!("fixtures/models/{}-{}.friq", v.plant, v.scalar.name());
    let bytes = std::fs::read(root().join(&name)).expect("model fixture");
    let model = deploy::load(&bytes, &name).expect("model loads on the host");
    let run = model
        .run_recorded(TrigSource::Libm, None)
        .expect("host run of the recorded plant");
    (run, model.info.rules)
}

/// Runs variant `v` in QEMU, checks it against the host's run of the same model and returns its
/// report line.
fn check(v: Variant) -> String {
    let elf = build(v);
    let out = run_qemu(v.core, &elf);
    let what = v.name();
    let (host, rules) = host_run(v);
    assert_eq!(field(&out, "scalar"), v.scalar.name(), "{what}\n{out}");
    assert_eq!(field(&out, "rules"), rules.to_string(), "{what}\n{out}");
    assert_eq!(
        field(&out, "steps"),
        host.steps.to_string(),
        "{what}: steps differ\n{out}"
    );
    assert_eq!(
        field(&out, "checksum"),
        format!("{:08x}", deploy::action_checksum(&host.actions)),
        "{what}: checksums differ"
    );
    assert_eq!(
        field(&out, "outcome"),
        host.outcome(),
        "{what}: outcomes differ"
    );
    let [vectors, text, rodata, data, bss] = section_sizes(&elf);
    let stack = format!(
        "main frame {} load {} decision {}",
        field(&out, "stack_main_frame"),
        field(&out, "stack_load"),
        field(&out, "stack_decision")
    );
    let mut line = format!(
        "{what}: flash {} (.text {text} .rodata {rodata} .data {data}) RAM {} (.data {data} .bss {bss}) | steps {} | outcome {} | checksum {} | controller {} B | stack {stack}",
        vectors + text + rodata + data,
        data + bss,
        field(&out, "steps"),
        field(&out, "outcome"),
        field(&out, "checksum"),
        field(&out, "controller_bytes"),
    );
    if v.harness {
        let host_actions: String = host
            .actions
            .iter()
            .map(|&a| char::from(b'0' + a as u8))
            .collect();
        assert_eq!(
            field(&out, "actions"),
            host_actions,
            "{what}: action sequences differ"
        );
        let optional = |key: &str| {
            out.lines()
                .find_map(|l| l.strip_prefix(key).and_then(|r| r.strip_prefix(": ")))
                .unwrap_or("-")
                .to_string()
        };
        line.push_str(&format!(
            " | decision {} | decision on f64 {} | mean {} | exact hit {} (on f64 {}) | interpolated {} | load {}",
            field(&out, "decision_instructions"),
            optional("decision_f64_instructions"),
            field(&out, "decision_mean_instructions"),
            optional("exact_hit_instructions"),
            optional("exact_hit_f64_instructions"),
            optional("interpolated_instructions"),
            field(&out, "load_instructions"),
        ));
    }
    line
}

#[test]
fn firmware_decides_as_the_host() {
    let report: Vec<String> = variants().into_iter().map(check).collect();
    for line in &report {
        println!("{line}");
    }
}
