//! The host-sized rule base (16384 rules, about 1.2 MB) must cost nothing for the capacity it does
//! not use: building an agent, or a deployed controller with a model loaded, writes only length
//! fields, so the pages of the unused capacity are never touched. Checked by the page faults the
//! construction takes (Linux's minor-fault count of this process). This file holds a single test
//! and is a test binary of its own (declared by friq-host, so built as the product is), so that
//! no other test thread faults meanwhile.

/// This process's minor page faults so far (field 10 of `/proc/self/stat`).
#[cfg(target_os = "linux")]
fn minor_faults() -> u64 {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("/proc/self/stat");
    // The command name (field 2) is parenthesised and may contain spaces: split after it.
    let after = &stat[stat.rfind(')').expect("a ')' in /proc/self/stat") + 2..];
    after
        .split(' ')
        .nth(7)
        .expect("field 10")
        .parse()
        .expect("a fault count")
}

#[cfg(target_os = "linux")]
#[test]
fn building_an_agent_leaves_the_unused_capacity_untouched() {
    use friq_host::config::Profile;
    use friq_host::setup;
    let profile = Profile::builtin("reference").unwrap();
    let corners = setup::corner_rules::<3>(&profile);
    // Warm up the allocator and the code paths once, so that only the agent itself is counted.
    drop(setup::agent::<3>(&profile, &corners).unwrap());
    let before = minor_faults();
    let agent = setup::agent::<3>(&profile, &corners).unwrap();
    let faults = minor_faults() - before;
    let bytes = std::mem::size_of_val(&agent.rules);
    assert_eq!(agent.rules.len(), 8);
    let pages = bytes / 4096;
    eprintln!("agent built with {faults} page faults; its rule base spans {pages} pages");
    if cfg!(debug_assertions) {
        // Unoptimised builds construct the value on the stack and copy it: nothing to check.
        return;
    }
    // The space and the learner's grids are small but touched in full (about 25 pages); the rule
    // base must add only the pages its 8 rules and its length fields sit on.
    assert!(
        faults < 64,
        "{faults} page faults to build an agent whose rule base spans {pages} pages"
    );

    // A host controller (space, rule base and grids at the host's capacities) with the
    // reference model loaded: the model's 110 rules and three 41-point universes.
    use friq_host::deploy::HostController;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/models/reference-f64.friq");
    let model = std::fs::read(path).unwrap();
    let load = || {
        let mut c: Box<HostController<f64>> = Box::default();
        c.load(&model).unwrap();
        c
    };
    // The warm-up controller stays alive, so that the counted one gets fresh pages rather
    // than the ones the warm-up touched.
    let warm = load();
    let before = minor_faults();
    let controller = load();
    let faults = minor_faults() - before;
    drop(warm);
    let pages = std::mem::size_of_val(&*controller) / 4096;
    eprintln!("controller built and loaded with {faults} page faults; it spans {pages} pages");
    assert_eq!(controller.rules().len(), 110);
    assert!(
        faults < 64,
        "{faults} page faults to build and load a controller that spans {pages} pages"
    );
}
