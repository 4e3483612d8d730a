//! Cost of the meshed-partner adhesion traction (2.15)–(2.16).
//!
//! `cargo bench -p interface --bench adhesion` prints two tables:
//! 1. cost per target point as the partner surface grows x4 and x16 at the
//!    paper's element size (0.8 nm), with the cell list (should stay flat),
//!    beside the all-pairs search (which grows with the partner);
//! 2. at the paper's mesh size, the cell list against the all-pairs search
//!    (every face tested against the cutoff; same result, bitwise) and against
//!    the plain all-pairs sum without cutoff (every face integrated).
//!
//! Plain `std::time`, single thread (a 1-thread rayon pool) so the figures do
//! not depend on the machine's load; the default run takes well under a
//! minute. `ADHESION_BENCH_TARGETS=N` changes the number of target points.

use fem::Vec3;
use interface::adhesion::{max_attractive_traction, tractions_with, LjParams, Options, Partner, PartnerMesh, Search, Target};
use std::time::Instant;

const NM: f64 = 1e-9;

/// Flat square partner of `n x n` quads of size `e` centred at the origin in z = 0.
fn flat_partner(n: usize, e: f64) -> (Vec<Vec3>, Vec<[u32; 4]>) {
    let half = 0.5 * n as f64 * e;
    let mut pos = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            pos.push(Vec3::new(-half + i as f64 * e, -half + j as f64 * e, 0.0));
        }
    }
    let mut faces = Vec::with_capacity(n * n);
    let w = (n + 1) as u32;
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let a = j * w + i;
            faces.push([a, a + 1, a + 1 + w, a + w]);
        }
    }
    (pos, faces)
}

/// Deterministic pseudo-random targets over a `side` x `side` square, gaps
/// 0.15–1 nm, normals tilted up to ~0.3 rad from -z.
fn targets(count: usize, side: f64) -> Vec<Target> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let x = (next() - 0.5) * side;
            let y = (next() - 0.5) * side;
            let gap = (0.15 + 0.85 * next()) * NM;
            let (tx, ty) = (0.3 * (next() - 0.5), 0.3 * (next() - 0.5));
            let l = (1.0 + tx * tx + ty * ty).sqrt();
            Target {
                x: Vec3::new(x, y, gap),
                n: Vec3::new(tx / l, ty / l, -1.0 / l),
                da: 0.0,
            }
        })
        .collect()
}

/// Best-of-five wall time of one `tractions_with` call (which prepares the
/// partner mesh and its cell grid, then queries every target), per target,
/// and of the preparation alone, per call. Single thread.
fn time_per_target(law: &LjParams, pos: &[Vec3], faces: &[[u32; 4]], tg: &[Target], search: Search) -> (f64, f64, Vec<Vec3>) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("rayon pool");
    let opts = Options {
        search,
        ..Options::default()
    };
    let partner = Partner::Mesh { positions: pos, faces };
    let mut out = pool.install(|| tractions_with(law, &partner, tg, &opts)).expect("tractions");
    let (mut best, mut prep) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        let t0 = Instant::now();
        out = pool.install(|| tractions_with(law, &partner, tg, &opts)).expect("tractions");
        best = best.min(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        let mesh = PartnerMesh::with_options(law, pos, faces, &opts).expect("mesh");
        prep = prep.min(t0.elapsed().as_secs_f64());
        std::hint::black_box(mesh.face_count());
    }
    ((best - prep).max(0.0) / tg.len() as f64, prep, out)
}

fn main() {
    let law = LjParams::WATER_COPPER;
    let e = 0.8 * NM;
    let count: usize = std::env::var("ADHESION_BENCH_TARGETS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    // Targets over the central 12.8 nm square, the same set for every partner size.
    let tg = targets(count, 12.8 * NM);

    println!(
        "adhesion traction from a flat meshed partner, element 0.8 nm, cutoff {:.3} nm, {count} targets, 1 thread",
        law.cutoff_m / NM
    );
    println!();
    println!(
        "{:>8} {:>8} {:>12} {:>10} {:>16} {:>20}",
        "faces", "area x", "us/target", "vs first", "prepare ms/call", "all-pairs us/target"
    );
    let mut first = None;
    for (k, n) in [(1, 24usize), (4, 48), (16, 96)] {
        let (pos, faces) = flat_partner(n, e);
        let (t, prep, _) = time_per_target(&law, &pos, &faces, &tg, Search::CellList);
        let (t_all, _, _) = time_per_target(&law, &pos, &faces, &tg, Search::AllPairs);
        let f = *first.get_or_insert(t);
        println!(
            "{:>8} {:>8} {:>12.2} {:>10.2} {:>16.3} {:>20.2}",
            faces.len(),
            k,
            t * 1e6,
            t / f,
            prep * 1e3,
            t_all * 1e6
        );
    }

    // The paper's substrate: an O-grid cylinder of radius 20 nm; its top
    // surface has about 1000 faces of ~0.8-1.1 nm. Use a 32 x 32 patch of
    // 0.8 nm faces (25.6 nm square, 1024 faces).
    println!();
    let (pos, faces) = flat_partner(32, e);
    let (t_cell, _, r_cell) = time_per_target(&law, &pos, &faces, &tg, Search::CellList);
    let (t_all, _, r_all) = time_per_target(&law, &pos, &faces, &tg, Search::AllPairs);
    let inf = law.untruncated();
    let (t_nocut, _, _) = time_per_target(&inf, &pos, &faces, &tg, Search::AllPairs);
    let same = r_cell
        .iter()
        .zip(&r_all)
        .all(|(a, b)| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    println!("paper mesh size: {} faces, {count} targets", faces.len());
    println!("{:>40} {:>12} {:>10}", "method", "us/target", "speed-up");
    println!("{:>40} {:>12.2} {:>10.2}", "cell list, cutoff", t_cell * 1e6, 1.0);
    println!("{:>40} {:>12.2} {:>10.2}", "all-pairs search, cutoff", t_all * 1e6, t_all / t_cell);
    println!(
        "{:>40} {:>12.2} {:>10.2}",
        "all-pairs sum, no cutoff",
        t_nocut * 1e6,
        t_nocut / t_cell
    );
    println!("cell list and all-pairs search bitwise identical: {same}");

    // What the solvers evaluate: the energy density u = -tr(sigma) (the
    // traction -u n), batched with A0's edge integrals in closed form,
    // against the trace of the Gauss-graded stress (how it was evaluated
    // before), on the paper-size patch flat (one polygon per face) and
    // warped by +-5 pm (four fan triangles per face, as the deformed copper).
    println!();
    println!("energy density u = -tr(sigma) (what the solvers apply), {count} targets, 1 thread");
    println!(
        "{:>22} {:>16} {:>16} {:>10} {:>14}",
        "partner", "batched us/tgt", "graded us/tgt", "speed-up", "max rel diff"
    );
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("rayon pool");
    for (name, warp) in [("flat, 1024 faces", 0.0), ("warped 5 pm, 1024", 5e-12)] {
        let (mut pos, faces) = flat_partner(32, e);
        for (k, p) in pos.iter_mut().enumerate() {
            p.z = warp * (((k * 7919) % 13) as f64 / 6.0 - 1.0);
        }
        let mesh = PartnerMesh::new(&law, &pos, &faces).expect("mesh");
        let (mut best_batch, mut best_graded) = (f64::INFINITY, f64::INFINITY);
        let (mut batch, mut graded) = (Vec::new(), Vec::new());
        for _ in 0..3 {
            let t0 = Instant::now();
            batch = pool.install(|| mesh.energy_densities(&tg));
            best_batch = best_batch.min(t0.elapsed().as_secs_f64());
            let t0 = Instant::now();
            graded = pool.install(|| tg.iter().map(|t| -mesh.stress(t.x).trace()).collect::<Vec<f64>>());
            best_graded = best_graded.min(t0.elapsed().as_secs_f64());
        }
        let scale = max_attractive_traction(&law);
        let diff = batch
            .iter()
            .zip(&graded)
            .map(|(a, b)| (a - b).abs() / scale.max(b.abs()))
            .fold(0.0, f64::max);
        let per = |t: f64| t / tg.len() as f64 * 1e6;
        println!(
            "{:>22} {:>16.2} {:>16.2} {:>10.2} {:>14.1e}",
            name,
            per(best_batch),
            per(best_graded),
            best_graded / best_batch,
            diff
        );
    }
}
