//! Criterion benchmarks of map workplaces on the largest shipped maps (600 x 600 pixels):
//! `cargo bench -p arnold-bench --bench maps [-- <group>]`.
//!
//! - `load`: the ROS YAML and PGM read into OccupancyGrid values;
//! - `edt`: the exact Euclidean distance transform (pixels/s);
//! - `free_space`: `FreeSpace::new`, the transform + erosion by the robot radius (clear pixel
//!   centres, exact in the band near obstacles) + the connected components (pixels/s);
//! - `cells`: `MapWorkplace::new`, classifying the 0.5 m coverage cells, and `reach`: the cells
//!   reachable from a start;
//! - `raster`: the field polygon with six trees filled at 0.02 m (pixels/s);
//! - `collisions`: the per-segment checker on random 0.1 m steps (a chaotic path's step) and on
//!   random segments across the map (segments/s).

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use arnold_core::freespace::{edt, raster, ros, FreeSpace, MapWorkplace, FREE, MAX_PIXELS};

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/maps")
        .join(rel)
}

fn map(name: &str, radius: f64) -> FreeSpace {
    let m = ros::load(&data(&format!("mrpb/{name}/map.yaml")), MAX_PIXELS).unwrap();
    FreeSpace::new(
        m.width,
        m.height,
        m.meta.resolution,
        [m.meta.origin[0], m.meta.origin[1]],
        radius,
        ros::classes(&m.data),
    )
    .unwrap()
}

/// A small deterministic generator (the bench must not depend on a crate's RNG stream).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn benches(c: &mut Criterion) {
    for name in ["maze", "office02"] {
        let yaml = data(&format!("mrpb/{name}/map.yaml"));
        let m = ros::load(&yaml, MAX_PIXELS).unwrap();
        let classes = ros::classes(&m.data);
        let px = (m.width * m.height) as u64;
        let mut g = c.benchmark_group(format!("maps/{name}"));
        g.sample_size(10).measurement_time(Duration::from_secs(3));
        g.bench_function("load", |b| {
            b.iter(|| ros::load(black_box(&yaml), MAX_PIXELS))
        });
        g.throughput(Throughput::Elements(px));
        let obstacle: Vec<bool> = classes.iter().map(|&c| c != FREE).collect();
        g.bench_function("edt", |b| {
            b.iter(|| edt::squared_distances(m.width, m.height, black_box(&obstacle), true))
        });
        g.bench_function("free_space", |b| {
            b.iter(|| {
                FreeSpace::new(
                    m.width,
                    m.height,
                    0.05,
                    [0.0; 2],
                    0.2,
                    black_box(classes.clone()),
                )
            })
        });
        let free = map(name, 0.2);
        let mw = MapWorkplace::new(free.clone(), 0.5).unwrap();
        g.throughput(Throughput::Elements(mw.grid().n_cells() as u64));
        g.bench_function("cells", |b| {
            b.iter(|| MapWorkplace::new(black_box(free.clone()), 0.5))
        });
        // A start: the first clear pixel centre.
        let i = free.safe_labels().iter().position(|&l| l != 0).unwrap();
        let start = free.pixel_centre(i % free.nx(), i / free.nx());
        g.bench_function("reach", |b| b.iter(|| mw.reach("start", black_box(start))));
        let (w, h) = (free.width(), free.height());
        let mut rng = Lcg(7);
        let steps: Vec<[[f64; 2]; 2]> = (0..20_000)
            .map(|_| {
                let a = [rng.next() * w, rng.next() * h];
                let t = rng.next() * std::f64::consts::TAU;
                [a, [a[0] + 0.1 * t.cos(), a[1] + 0.1 * t.sin()]]
            })
            .collect();
        g.throughput(Throughput::Elements(steps.len() as u64));
        g.bench_function("collisions/step_0.1m", |b| {
            b.iter(|| {
                steps
                    .iter()
                    .filter(|s| free.segment_clear(s[0], s[1]))
                    .count()
            })
        });
        let long: Vec<[[f64; 2]; 2]> = (0..2_000)
            .map(|_| {
                [
                    [rng.next() * w, rng.next() * h],
                    [rng.next() * w, rng.next() * h],
                ]
            })
            .collect();
        g.throughput(Throughput::Elements(long.len() as u64));
        g.bench_function("collisions/across_map", |b| {
            b.iter(|| {
                long.iter()
                    .filter_map(|s| free.first_hit(s[0], s[1]))
                    .count()
            })
        });
        g.finish();
    }
    let text = std::fs::read_to_string(data("field.geojson")).unwrap();
    // The shipped field: outer ring and six 16-gon trees, parsed here by hand from the file's
    // coordinate lists (the bench avoids a JSON dependency).
    let nums: Vec<f64> = text
        .split(|ch: char| !(ch.is_ascii_digit() || ch == '.' || ch == '-'))
        .filter_map(|t| t.parse().ok())
        .collect();
    let coords_start = text.find("\"coordinates\"").unwrap();
    let n_before = text[..coords_start]
        .split(|ch: char| !(ch.is_ascii_digit() || ch == '.' || ch == '-'))
        .filter(|t| t.parse::<f64>().is_ok())
        .count();
    let pts: Vec<[f64; 2]> = nums[n_before..].chunks(2).map(|p| [p[0], p[1]]).collect();
    let mut rings = vec![pts[..6].to_vec()];
    for k in 0..6 {
        rings.push(pts[6 + 17 * k..6 + 17 * (k + 1)].to_vec());
    }
    let polys = raster::validate(&[rings]).unwrap();
    let res = 0.02;
    let (nx, ny) = ((40.0 / res) as usize, (25.0 / res) as usize);
    let mut g = c.benchmark_group("maps/field");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements((nx * ny) as u64));
    g.bench_function("raster_0.02m", |b| {
        b.iter(|| raster::fill(black_box(&polys), [0.0, 0.0], res, nx, ny))
    });
    g.finish();
}

criterion_group!(maps, benches);
criterion_main!(maps);
