//! The exact squared Euclidean distance transform of a pixel grid (Felzenszwalb and Huttenlocher,
//! "Distance transforms of sampled functions", 2012): two passes of the lower envelope of
//! parabolas, O(pixels).

/// Squared distance of a value that has no finite source (larger than any grid distance).
const FAR: f64 = 1e30;

/// One 1-D pass: `out[q] = min_p (q − p)² + f[p]`, with `f[p] = FAR` meaning "no source"; `v` and
/// `z` are scratch buffers of length `f.len()` and `f.len() + 1`.
fn envelope(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0usize;
    let mut any = false;
    for q in 0..n {
        if f[q] >= FAR {
            continue;
        }
        if !any {
            v[0] = q;
            z[0] = f64::NEG_INFINITY;
            z[1] = f64::INFINITY;
            any = true;
            continue;
        }
        let fq = f[q] + (q * q) as f64;
        loop {
            let p = v[k];
            let s = (fq - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k] && k > 0 {
                k -= 1;
            } else if s <= z[k] {
                // k == 0 and the new parabola is below the only one kept: replace it.
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            } else {
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
        }
    }
    if !any {
        out.fill(FAR);
        return;
    }
    let mut j = 0usize;
    for (q, o) in out.iter_mut().enumerate() {
        while z[j + 1] < q as f64 {
            j += 1;
        }
        let d = q as f64 - v[j] as f64;
        *o = d * d + f[v[j]];
    }
}

/// Squared distances, in pixel units, from every pixel centre to the nearest *source* pixel
/// centre, where the sources are the pixels with `source[i]` and, if `border`, the ring of
/// pixels just outside the grid (so the distance never exceeds the distance to the edge plus
/// half a pixel). Row-major `(ny, nx)`; exact integers.
pub fn squared_distances(nx: usize, ny: usize, source: &[bool], border: bool) -> Vec<u32> {
    assert_eq!(source.len(), nx * ny);
    let m = nx.max(ny) + 2;
    let (mut f, mut out) = (vec![0.0; m], vec![0.0; m]);
    let (mut v, mut z) = (vec![0usize; m], vec![0.0; m + 1]);
    let mut g = vec![0.0f64; nx * ny];
    // Pass 1, along each row (with the border as sources at -1 and nx).
    let pad = usize::from(border);
    let lenx = nx + 2 * pad;
    for iy in 0..ny {
        for (i, fi) in f.iter_mut().enumerate().take(lenx) {
            let x = i as isize - pad as isize;
            *fi = if x < 0 || x >= nx as isize || source[iy * nx + x as usize] {
                0.0
            } else {
                FAR
            };
        }
        envelope(&f[..lenx], &mut out[..lenx], &mut v, &mut z);
        g[iy * nx..(iy + 1) * nx].copy_from_slice(&out[pad..pad + nx]);
    }
    // Pass 2, along each column (the border rows are sources in every column).
    let leny = ny + 2 * pad;
    let mut d = vec![0u32; nx * ny];
    for ix in 0..nx {
        for (i, fi) in f.iter_mut().enumerate().take(leny) {
            let y = i as isize - pad as isize;
            *fi = if y < 0 || y >= ny as isize {
                0.0
            } else {
                g[y as usize * nx + ix]
            };
        }
        envelope(&f[..leny], &mut out[..leny], &mut v, &mut z);
        for iy in 0..ny {
            let val = out[iy + pad];
            d[iy * nx + ix] = if val >= FAR { u32::MAX } else { val as u32 };
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over every source (and the border ring).
    fn brute(nx: usize, ny: usize, source: &[bool], border: bool) -> Vec<u32> {
        let mut d = vec![u32::MAX; nx * ny];
        let (nxi, nyi) = (nx as i64, ny as i64);
        for iy in 0..nyi {
            for ix in 0..nxi {
                let mut best = u64::MAX;
                for sy in -1..=nyi {
                    for sx in -1..=nxi {
                        let inside = (0..nxi).contains(&sx) && (0..nyi).contains(&sy);
                        let src = if inside {
                            source[(sy * nxi + sx) as usize]
                        } else {
                            border
                        };
                        if src {
                            let e = ((ix - sx).pow(2) + (iy - sy).pow(2)) as u64;
                            best = best.min(e);
                        }
                    }
                }
                d[(iy * nxi + ix) as usize] = if best == u64::MAX {
                    u32::MAX
                } else {
                    best as u32
                };
            }
        }
        d
    }

    #[test]
    fn matches_brute_force_on_pseudo_random_grids() {
        let mut seed = 12345u64;
        for case in 0..200 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let nx = 1 + (seed >> 33) as usize % 13;
            let ny = 1 + (seed >> 45) as usize % 11;
            let density = (case % 5) as u64;
            let source: Vec<bool> = (0..nx * ny)
                .map(|_| {
                    seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
                    (seed >> 60) < density
                })
                .collect();
            for border in [false, true] {
                assert_eq!(
                    squared_distances(nx, ny, &source, border),
                    brute(nx, ny, &source, border),
                    "case {case} {nx}x{ny} border {border}"
                );
            }
        }
    }

    #[test]
    fn no_source_is_far() {
        assert!(squared_distances(3, 2, &[false; 6], false)
            .iter()
            .all(|&d| d == u32::MAX));
        // With the border only, the centre of a 5 x 5 grid is 3 pixels from the ring.
        assert_eq!(squared_distances(5, 5, &[false; 25], true)[12], 9);
    }
}
