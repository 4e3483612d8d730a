//! Benchmark (ignored by default): the default spreading scene (mesh 1) for
//! 1000 steps over iceoryx2 and in-process, back to back. Prints the
//! wall-time ratio and the time per interface exchange.
//!
//!   cargo test -p tests --test bench_transport -- --ignored --nocapture
//!
//! Set MMCL_BENCH_STEPS to change the step count. Run it on a quiet
//! machine: on a loaded one every exchange waits for the scheduler to wake
//! the peer process, which the in-process run never does.

use tests::*;

fn summary(dir: &std::path::Path) -> serde_json::Value {
    read_summary(dir)
}

#[test]
#[ignore]
fn ipc_against_in_process() {
    let steps = std::env::var("MMCL_BENCH_STEPS").unwrap_or_else(|_| "1000".into());
    let d = scratch("bench");
    let scene = repo().join("scenes/droplet-spreading.toml");
    let s = scene.to_str().unwrap();
    let mut wall = Vec::new();
    for (mode, extra) in [("ipc", vec!["--run-id", "bench"]), ("in-process", vec!["--in-process"])] {
        let out = d.join(mode);
        let mut args = vec!["run", s, "--quiet", "--max-steps", &steps, "--out", out.to_str().unwrap()];
        args.extend(extra);
        let o = coupler(&args);
        assert!(o.status.success(), "{mode}: {}", String::from_utf8_lossy(&o.stderr));
        let j = summary(&out);
        println!(
            "{mode}: {} steps, wall {:.3} s, {:.3e} s per exchange",
            j["steps"],
            j["wall_s"].as_f64().unwrap(),
            j["wall_per_exchange_s"].as_f64().unwrap()
        );
        wall.push(j["wall_s"].as_f64().unwrap());
    }
    println!("wall-time ratio ipc / in-process: {:.4}", wall[0] / wall[1]);
}
