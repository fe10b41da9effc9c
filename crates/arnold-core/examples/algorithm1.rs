//! The paper's Algorithm 1 (docs/conventions.md#candidates) timed once: `cargo run --release -p
//! arnold-core --example algorithm1 -- [exact|fast] [threads] [repeats]`.

use std::time::Instant;

use arnold_core::{build_candidates, Control, Mode, Robot, Search, Workplace};

/// CPU time (user + system) of the whole process so far, from `/proc/self/stat` (Linux; clock
/// ticks of 1/100 s), if available.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: u64 = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(ticks as f64 / 100.0)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = Mode::parse(args.get(1).map_or("fast", |s| s.as_str())).expect("mode");
    let threads: usize = args.get(2).map_or(1, |s| s.parse().expect("threads"));
    let repeats: usize = args.get(3).map_or(1, |s| s.parse().expect("repeats"));
    let robot = Robot {
        mode,
        ..Robot::default()
    };
    let ws = Workplace::new(20.0, 20.0, 1.0).expect("workplace");
    let search = Search::paper();
    let starts: Vec<[f64; 2]> = (0..=100)
        .flat_map(|i| (0..=100).map(move |j| [i as f64 * 0.1, j as f64 * 0.1]))
        .collect();
    let mut best = f64::INFINITY;
    let mut count = 0;
    let c0 = cpu_seconds().unwrap_or(f64::NAN);
    for _ in 0..repeats {
        let t = Instant::now();
        let c = build_candidates(
            &robot,
            &ws,
            &starts,
            &search,
            Some(threads),
            &Control::new(),
        )
        .expect("search");
        best = best.min(t.elapsed().as_secs_f64());
        count = c.len();
    }
    let cpu = (cpu_seconds().unwrap_or(f64::NAN) - c0) / repeats as f64;
    println!(
        "mode={} threads={threads} path={} starts={} records={count} best_of_{repeats}: best wall {best:.4} s, mean cpu {cpu:.3} s",
        mode.as_str(),
        arnold_core::fast::active_path(),
        starts.len(),
    );
}
