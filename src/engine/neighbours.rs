//! O(N) cell-linked-list neighbour search, one cell grid per smoothing-length level.
//!
//! A pair (i, j) interacts within `reach_ij = factor·(h_i + h_j)/2` (the kernel support of the
//! pair-averaged h). Particles are grouped into levels of similar h (within a factor 1.5), and
//! each level gets its own grid with square cells of side `factor·H/2` (H its largest h). The
//! candidates of particle i in level k are the cells of k within `⌈(factor·(h_i + H_k)/2) /
//! cell_k⌉` of i's position (5×5 cells within a level). With water at 0.5 mm beside rock at
//! 0.25 mm, the rock, most of the particles, searches its own fine grid: a sixth of the
//! candidates one grid sized for the water gives it. Half-support cells cut the candidates per
//! particle from 9·(2h)² to 25·h² of area, i.e. from 2.9 to 2.0 per neighbour.
//!
//! Particles are sorted into cells by a stable counting sort and levels are visited in order,
//! so the neighbour order (and every sum over it) is the same for any thread count. An optional
//! periodic x-range wraps cells and distances (minimum image).

use rayon::prelude::*;

/// Periodic x-interval `[x0, x0 + length)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodic {
    pub x0: f64,
    pub length: f64,
}

/// Particles whose h lie within this factor of the level's smallest share a level.
const LEVEL_RATIO: f64 = 1.5;

/// Cells per support length.
const SUB: f64 = 2.0;

#[derive(Debug, Clone, Default)]
struct Level {
    /// Largest h in the level.
    h: f64,
    cell_x: f64,
    cell_y: f64,
    x0: f64,
    y0: f64,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c+1]` indexes `sorted` for cell c.
    start: Vec<u32>,
    sorted: Vec<u32>,
    /// Scratch of the counting sort: the next free place of each cell in `sorted`.
    fill: Vec<u32>,
    /// x, y and h of the particles of `sorted`, in its order: a cell row's candidates are
    /// then contiguous in memory for the vector distance test.
    xs: Vec<f64>,
    ys: Vec<f64>,
    hs: Vec<f64>,
}

/// One run of candidates (a row of cells): their indices and their x, y and h.
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    pub j: &'a [u32],
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub h: &'a [f64],
}

#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    periodic: Option<Periodic>,
    levels: Vec<Level>,
    /// `span[a * levels + b]`: cells to scan either side in level b from a particle of level a.
    span: Vec<i64>,
    level_of: Vec<u8>,
    /// Cell of each particle in its own level, `cy·nx + cx`.
    cell_of: Vec<u32>,
}

/// Error when positions cannot be binned (non-finite or absurdly spread coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct GridError(pub String);

/// `⌊v⌋` for |v| < 2⁶³ without a libm call (x86-64 without SSE4.1 has no rounding
/// instruction, and LLVM may evaluate a `floor` call even on the branch not taken).
#[inline]
fn floor_i64(v: f64) -> i64 {
    let t = v as i64;
    t - ((t as f64) > v) as i64
}

/// Particles per parallel piece of the grid build (smaller scenes build on one thread: the
/// split would cost more than it saves).
const PAR_MIN: usize = 16_384;

/// Most cells scanned either side of a particle; levels further apart share one grid.
const MAX_SPAN: i64 = 16;

/// Group the distinct smoothing lengths into levels; returns each level's largest h.
fn level_hs(h: &[f64]) -> Vec<f64> {
    // The distinct values, at most 65 kept per piece (more: every h is a candidate), then
    // sorted, so the pieces' order does not matter.
    let add = |a: &mut Vec<f64>, v: f64| {
        if a.len() <= 64 && !a.contains(&v) {
            a.push(v);
        }
    };
    let distinct = h
        .par_chunks(PAR_MIN)
        .map(|piece| {
            let (mut a, mut last) = (Vec::new(), f64::NAN);
            for &v in piece {
                if v != last {
                    last = v;
                    add(&mut a, v);
                }
            }
            a
        })
        .reduce(Vec::new, |mut a, b| {
            b.into_iter().for_each(|v| add(&mut a, v));
            a
        });
    let mut hs = if distinct.len() > 64 {
        h.to_vec()
    } else {
        distinct
    };
    hs.sort_by(f64::total_cmp);
    hs.dedup();
    let mut out: Vec<f64> = Vec::new();
    let mut lo = f64::NAN;
    for v in hs {
        if out.is_empty() || v > lo * LEVEL_RATIO {
            out.push(v);
            lo = v;
        } else {
            *out.last_mut().unwrap() = v;
        }
    }
    // The coarsest level searching the finest scans ⌈(H_max + H_min)/(2 H_min)⌉ cells.
    if let (Some(&a), Some(&b)) = (out.first(), out.last()) {
        if (SUB * (a + b) / (2.0 * a)).ceil() as i64 > MAX_SPAN {
            return vec![b];
        }
    }
    out
}

/// Stable counting sort of the particles into the cells of their levels: fills each level's
/// `start` and `sorted`. Every level's cells are split into `pieces` ranges, and piece p
/// takes range p of every level in one pass over the particles, in parallel with the other
/// pieces. A piece writes only its own cells' counts and its own slices of `sorted`, so there
/// are no shared writes, and the result, the unique stable order, is the same for any
/// number of pieces.
fn sort_into_cells(levels: &mut [Level], level_of: &[u8], cell_of: &[u32], pieces: usize) {
    let nl = levels.len();
    fn run<T: Send>(tasks: Vec<T>, f: impl Fn(T) + Sync + Send) {
        if tasks.len() == 1 {
            tasks.into_iter().for_each(f);
        } else {
            tasks.into_par_iter().for_each(f);
        }
    }
    // Count, in pieces of equal cell ranges: start[c + 1] = particles in the piece's cells
    // up to c; then each piece shifted by the particles of the pieces before it.
    let mut count: Vec<Vec<(usize, &mut [u32])>> = (0..pieces).map(|_| Vec::new()).collect();
    for l in levels.iter_mut() {
        let per = (l.nx * l.ny).div_ceil(pieces);
        let mut rest: &mut [u32] = &mut l.start[1..];
        for (p, task) in count.iter_mut().enumerate() {
            let len = per.min(rest.len());
            let (chunk, tail) = std::mem::take(&mut rest).split_at_mut(len);
            rest = tail;
            task.push((p * per, chunk));
        }
    }
    run(count, |mut task: Vec<(usize, &mut [u32])>| {
        for (&k, &c) in level_of.iter().zip(cell_of) {
            let (c0, counts) = &mut task[k as usize];
            let d = (c as usize).wrapping_sub(*c0);
            if d < counts.len() {
                counts[d] += 1;
            }
        }
        for (_, counts) in task {
            let mut sum = 0;
            for v in counts.iter_mut() {
                sum += *v;
                *v = sum;
            }
        }
    });
    if pieces > 1 {
        let mut shift: Vec<(u32, &mut [u32])> = Vec::new();
        for l in levels.iter_mut() {
            let per = (l.nx * l.ny).div_ceil(pieces);
            let mut before = 0;
            for chunk in l.start[1..].chunks_mut(per) {
                let own = chunk[chunk.len() - 1];
                shift.push((before, chunk));
                before += own;
            }
        }
        shift.into_par_iter().for_each(|(before, chunk)| {
            chunk.iter_mut().for_each(|v| *v += before);
        });
    }
    // Place, in pieces of about equal particle counts: (first cell, the level's `start`, the
    // cells' next free places, the piece's slice of `sorted`) per level.
    type Place<'a> = (usize, &'a [u32], &'a mut [u32], &'a mut [u32]);
    let mut place: Vec<Vec<Place>> = (0..pieces).map(|_| Vec::with_capacity(nl)).collect();
    for l in levels.iter_mut() {
        let cells = l.nx * l.ny;
        let m = l.start[cells] as usize;
        super::particles::resize_zeroed(&mut l.sorted, m, 0);
        super::particles::resize_zeroed(&mut l.fill, cells, 0);
        let Level {
            start,
            sorted,
            fill,
            ..
        } = l;
        let start: &[u32] = start;
        let (mut sorted, mut fill): (&mut [u32], &mut [u32]) = (sorted, fill);
        let mut c0 = 0;
        for (p, task) in place.iter_mut().enumerate() {
            let c1 = if p + 1 == pieces {
                cells
            } else {
                start[..cells]
                    .partition_point(|&s| (s as usize) * pieces < (p + 1) * m)
                    .max(c0)
            };
            let (f, rest) = std::mem::take(&mut fill).split_at_mut(c1 - c0);
            fill = rest;
            let (s, rest) =
                std::mem::take(&mut sorted).split_at_mut((start[c1] - start[c0]) as usize);
            sorted = rest;
            task.push((c0, start, f, s));
            c0 = c1;
        }
    }
    run(place, |mut task: Vec<Place>| {
        let base: Vec<u32> = task
            .iter_mut()
            .map(|(c0, start, fill, _)| {
                fill.copy_from_slice(&start[*c0..*c0 + fill.len()]);
                start[*c0]
            })
            .collect();
        for (i, (&k, &c)) in level_of.iter().zip(cell_of).enumerate() {
            let (c0, _, fill, out) = &mut task[k as usize];
            let d = (c as usize).wrapping_sub(*c0);
            if d < fill.len() {
                out[(fill[d] - base[k as usize]) as usize] = i as u32;
                fill[d] += 1;
            }
        }
    });
}

impl CellGrid {
    /// Rebuild for the given positions and smoothing lengths; `factor` is the kernel support
    /// in units of h (pairs interact within `factor·(h_i + h_j)/2`).
    pub fn build(
        &mut self,
        x: &[f64],
        y: &[f64],
        h: &[f64],
        factor: f64,
        periodic: Option<Periodic>,
    ) -> Result<(), GridError> {
        let n = x.len();
        if let Some(i) = (0..n)
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .find_first(|&i| !(x[i].is_finite() && y[i].is_finite()))
        {
            return Err(GridError(format!("particle {i} has a non-finite position")));
        }
        self.periodic = periodic;
        let hs = level_hs(h);
        if self.levels.len() != hs.len() || self.levels.iter().zip(&hs).any(|(l, &v)| l.h != v) {
            self.levels = hs
                .iter()
                .map(|&v| Level {
                    h: v,
                    ..Default::default()
                })
                .collect();
            let nl = hs.len();
            self.span = (0..nl * nl)
                .map(|k| {
                    let (a, b) = (hs[k / nl], hs[k % nl]);
                    (SUB * (a + b) / (2.0 * b)).ceil() as i64
                })
                .collect();
        }
        super::particles::resize_zeroed(&mut self.level_of, n, 0);
        self.level_of
            .par_iter_mut()
            .zip(h.par_iter())
            .with_min_len(PAR_MIN)
            .for_each(|(l, &v)| *l = hs.iter().position(|&k| v <= k).unwrap_or(0) as u8);
        let nl = self.levels.len();
        // Bounding box per level (min/max: the same whatever the split between threads).
        let level_of = &self.level_of;
        let empty = || vec![[f64::MAX, f64::MIN, f64::MAX, f64::MIN]; nl];
        let bb = (0..n)
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .fold(empty, |mut bb, i| {
                let b = &mut bb[level_of[i] as usize];
                b[0] = b[0].min(x[i]);
                b[1] = b[1].max(x[i]);
                b[2] = b[2].min(y[i]);
                b[3] = b[3].max(y[i]);
                bb
            })
            .reduce(empty, |mut a, b| {
                for (a, b) in a.iter_mut().zip(&b) {
                    *a = [
                        a[0].min(b[0]),
                        a[1].max(b[1]),
                        a[2].min(b[2]),
                        a[3].max(b[3]),
                    ];
                }
                a
            });
        let mut cells = 0usize;
        for (l, b) in self.levels.iter_mut().zip(&bb) {
            let cell = factor * l.h / SUB;
            let (cell_x, nx, x0) = match periodic {
                Some(p) => {
                    let nx = ((p.length / cell).floor() as usize).max(1);
                    (p.length / nx as f64, nx, p.x0)
                }
                None => {
                    let nx = ((b[1] - b[0]) / cell).floor() as usize + 1;
                    (cell, nx, b[0])
                }
            };
            let ny = ((b[3] - b[2]) / cell).floor() as usize + 1;
            cells = cells.saturating_add(nx.saturating_mul(ny));
            if cells > 50_000_000 {
                return Err(GridError(format!(
                    "particles spread over {:.3e} m × {:.3e} m: too many cells ({nx}×{ny})",
                    b[1] - b[0],
                    b[3] - b[2]
                )));
            }
            (l.cell_x, l.cell_y, l.x0, l.y0, l.nx, l.ny) = (cell_x, cell, x0, b[2], nx, ny);
            l.start.clear();
            l.start.resize(nx * ny + 1, 0);
        }
        super::particles::resize_zeroed(&mut self.cell_of, n, 0);
        let (levels, level_of) = (&self.levels, &self.level_of);
        self.cell_of
            .par_iter_mut()
            .enumerate()
            .with_min_len(PAR_MIN)
            .for_each(|(i, c)| {
                let l = &levels[level_of[i] as usize];
                let (cx, cy) = Self::raw_cell(l, periodic, x[i], y[i]);
                let (cx, cy) = (cx.clamp(0, l.nx as i64 - 1), cy.clamp(0, l.ny as i64 - 1));
                *c = (cy as usize * l.nx + cx as usize) as u32;
            });
        let pieces = if n >= 2 * PAR_MIN {
            rayon::current_num_threads().clamp(1, n / PAR_MIN)
        } else {
            1
        };
        sort_into_cells(&mut self.levels, &self.level_of, &self.cell_of, pieces);
        for l in &mut self.levels {
            let m = l.sorted.len();
            for v in [&mut l.xs, &mut l.ys, &mut l.hs] {
                super::particles::resize_zeroed(v, m, 0.0);
            }
            (
                l.xs.par_iter_mut(),
                l.ys.par_iter_mut(),
                l.hs.par_iter_mut(),
            )
                .into_par_iter()
                .zip(l.sorted.par_iter())
                .with_min_len(PAR_MIN)
                .for_each(|((a, b, c), &i)| {
                    (*a, *b, *c) = (x[i as usize], y[i as usize], h[i as usize])
                });
        }
        Ok(())
    }

    /// Cell coordinates of a point in a level's grid, unclamped (x wrapped when periodic).
    #[inline]
    fn raw_cell(l: &Level, periodic: Option<Periodic>, x: f64, y: f64) -> (i64, i64) {
        let cx = match periodic {
            Some(p) => floor_i64((x - p.x0) / l.cell_x).rem_euclid(l.nx as i64),
            None => floor_i64((x - l.x0) / l.cell_x),
        };
        (cx, floor_i64((y - l.y0) / l.cell_y))
    }

    /// Number of particles the grid was built for.
    pub fn len(&self) -> usize {
        self.level_of.len()
    }

    pub fn is_empty(&self) -> bool {
        self.level_of.is_empty()
    }

    /// Whether x wraps (minimum image).
    #[inline]
    pub fn is_periodic(&self) -> bool {
        self.periodic.is_some()
    }

    /// The periodic x-interval, if x wraps.
    pub fn periodic(&self) -> Option<Periodic> {
        self.periodic
    }

    /// The period in x, if periodic.
    pub fn period(&self) -> Option<f64> {
        self.periodic.map(|p| p.length)
    }

    /// Minimum-image separation `x_i − x_j` in x.
    #[inline]
    pub fn dx(&self, xi: f64, xj: f64) -> f64 {
        let d = xi - xj;
        match self.periodic {
            Some(p) => {
                let v = d / p.length;
                // Nearest integer, half away from zero, without a libm call.
                let k = (v + 0.5f64.copysign(v)) as i64 as f64;
                d - p.length * k
            }
            None => d,
        }
    }

    /// Call `f(j)` for every candidate j of particle i (i itself included): a superset of the
    /// particles within `factor·(h_i + h_j)/2`, in a fixed order. The caller filters by
    /// distance. `x`, `y` are the positions the grid was built for.
    #[inline]
    pub fn for_each_candidate(&self, i: usize, x: &[f64], y: &[f64], mut f: impl FnMut(usize)) {
        for run in self.candidate_runs(i, x, y) {
            for &j in run.j {
                f(j as usize);
            }
        }
    }

    /// The candidates of [`for_each_candidate`](Self::for_each_candidate), in the same order,
    /// as runs of consecutive cells: one slice per row of cells (two where a periodic row
    /// wraps), so a caller can filter a run without a call per candidate.
    #[inline(always)]
    pub fn candidate_runs<'a>(&'a self, i: usize, x: &[f64], y: &[f64]) -> CandidateRuns<'a> {
        CandidateRuns {
            grid: self,
            a: self.level_of[i] as usize,
            cell: self.cell_of[i],
            x: x[i],
            y: y[i],
            next_level: 0,
            level: None,
            cols: [(0, 0); 2],
            ncols: 0,
            col: 0,
            row: 0,
            row_hi: 0,
        }
    }
}

/// Iterator over the candidate runs of one particle; see [`CellGrid::candidate_runs`].
pub struct CandidateRuns<'a> {
    grid: &'a CellGrid,
    /// Level of the particle, its cell there and its position.
    a: usize,
    cell: u32,
    x: f64,
    y: f64,
    next_level: usize,
    /// The level being walked, its column ranges `[lo, hi)` (ascending), the next range and
    /// the rows left.
    level: Option<&'a Level>,
    cols: [(usize, usize); 2],
    ncols: usize,
    col: usize,
    row: usize,
    row_hi: usize,
}

impl<'a> CandidateRuns<'a> {
    /// Set up the walk of level b; false if no cell of it is in reach.
    #[inline(always)]
    fn enter(&mut self, b: usize) -> bool {
        let g = self.grid;
        let l = &g.levels[b];
        let m = g.span[self.a * g.levels.len() + b];
        let (cx, cy) = if self.a == b {
            let c = self.cell as usize;
            ((c % l.nx) as i64, (c / l.nx) as i64)
        } else {
            CellGrid::raw_cell(l, g.periodic, self.x, self.y)
        };
        let y_lo = (cy - m).max(0);
        let y_hi = (cy + m).min(l.ny as i64 - 1);
        if y_lo > y_hi {
            return false;
        }
        let nx = l.nx as i64;
        if g.periodic.is_some() && 2 * m + 1 >= nx {
            // Every column once.
            (self.cols[0], self.ncols) = ((0, l.nx), 1);
        } else if g.periodic.is_some() {
            let (lo, hi) = ((cx - m).rem_euclid(nx), (cx + m).rem_euclid(nx));
            if lo <= hi {
                (self.cols[0], self.ncols) = ((lo as usize, hi as usize + 1), 1);
            } else {
                self.cols = [(0, hi as usize + 1), (lo as usize, l.nx)];
                self.ncols = 2;
            }
        } else {
            let (lo, hi) = ((cx - m).max(0), (cx + m).min(nx - 1));
            if lo > hi {
                return false;
            }
            (self.cols[0], self.ncols) = ((lo as usize, hi as usize + 1), 1);
        }
        self.level = Some(l);
        (self.col, self.row, self.row_hi) = (0, y_lo as usize, y_hi as usize);
        true
    }
}

impl<'a> Iterator for CandidateRuns<'a> {
    type Item = Run<'a>;

    #[inline(always)]
    fn next(&mut self) -> Option<Run<'a>> {
        loop {
            if let Some(l) = self.level {
                if self.row <= self.row_hi {
                    let (lo, hi) = self.cols[self.col];
                    let base = self.row * l.nx;
                    let (k0, k1) = (l.start[base + lo], l.start[base + hi]);
                    self.col += 1;
                    if self.col == self.ncols {
                        (self.col, self.row) = (0, self.row + 1);
                    }
                    let k = k0 as usize..k1 as usize;
                    return Some(Run {
                        j: &l.sorted[k.clone()],
                        x: &l.xs[k.clone()],
                        y: &l.ys[k.clone()],
                        h: &l.hs[k],
                    });
                }
                self.level = None;
            }
            if self.next_level == self.grid.levels.len() {
                return None;
            }
            self.next_level += 1;
            self.enter(self.next_level - 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pairs within `factor·(h_i + h_j)/2` by brute force.
    fn brute(
        x: &[f64],
        y: &[f64],
        h: &[f64],
        factor: f64,
        per: Option<Periodic>,
    ) -> Vec<Vec<usize>> {
        let g = CellGrid {
            periodic: per,
            ..Default::default()
        };
        (0..x.len())
            .map(|i| {
                (0..x.len())
                    .filter(|&j| {
                        let dx = g.dx(x[i], x[j]);
                        let dy = y[i] - y[j];
                        let r = factor * 0.5 * (h[i] + h[j]);
                        dx * dx + dy * dy < r * r
                    })
                    .collect()
            })
            .collect()
    }

    /// Pseudo-random numbers in [0, 1) (an LCG, so the tests need no extra crate).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn cell_lists_find_exactly_the_brute_force_neighbours() {
        let mut rnd = uniform(12345);
        let n = 600;
        let x: Vec<f64> = (0..n).map(|_| rnd() * 10.0).collect();
        let y: Vec<f64> = (0..n).map(|_| rnd() * 7.0).collect();
        let pick = |v: &[f64], r: f64| v[((r * v.len() as f64) as usize).min(v.len() - 1)];
        // One level; two levels (0.2 and 0.4 with 0.25 inside the first); levels so far apart
        // that they share one grid; the blocks in different places (a fine level off the coarse
        // one's bounding box).
        let sets: [&[f64]; 4] = [&[0.45], &[0.2, 0.25, 0.4], &[0.01, 0.45], &[0.1, 0.2, 0.8]];
        for hs in sets {
            let h: Vec<f64> = (0..n).map(|_| pick(hs, rnd())).collect();
            let xs: Vec<f64> = x
                .iter()
                .zip(&h)
                .map(|(&x, &h)| if h < 0.15 { x * 0.3 + 7.0 } else { x })
                .collect();
            for per in [
                None,
                Some(Periodic {
                    x0: 0.0,
                    length: 10.0,
                }),
            ] {
                let factor = 2.0;
                let mut g = CellGrid::default();
                g.build(&xs, &y, &h, factor, per).unwrap();
                let want = brute(&xs, &y, &h, factor, per);
                for i in 0..n {
                    let mut got = Vec::new();
                    g.for_each_candidate(i, &xs, &y, |j| {
                        let dx = g.dx(xs[i], xs[j]);
                        let dy = y[i] - y[j];
                        let r = factor * 0.5 * (h[i] + h[j]);
                        if dx * dx + dy * dy < r * r {
                            got.push(j);
                        }
                    });
                    let len = got.len();
                    got.sort();
                    got.dedup();
                    assert_eq!(got.len(), len, "a candidate visited twice");
                    assert_eq!(got, want[i], "particle {i}, h {hs:?}, periodic {per:?}");
                }
            }
        }
    }

    #[test]
    fn the_cell_sort_is_the_same_in_any_number_of_pieces() {
        let mut rnd = uniform(987);
        let n = 5000;
        let x: Vec<f64> = (0..n).map(|_| rnd() * 10.0).collect();
        // Rows of different density, so pieces of equal counts differ from equal cell ranges.
        let y: Vec<f64> = (0..n).map(|_| rnd().powi(3) * 7.0).collect();
        for hs in [&[0.3][..], &[0.2, 0.4]] {
            let h: Vec<f64> = (0..n).map(|i| hs[i % hs.len()]).collect();
            let mut g = CellGrid::default();
            g.build(&x, &y, &h, 2.0, None).unwrap();
            // The plain serial stable counting sort.
            let want: Vec<(Vec<u32>, Vec<u32>)> = g
                .levels
                .iter()
                .enumerate()
                .map(|(k, l)| {
                    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); l.nx * l.ny];
                    for i in 0..n {
                        if g.level_of[i] as usize == k {
                            cells[g.cell_of[i] as usize].push(i as u32);
                        }
                    }
                    let mut start = vec![0];
                    for c in &cells {
                        start.push(start.last().unwrap() + c.len() as u32);
                    }
                    (start, cells.concat())
                })
                .collect();
            for pieces in [1, 2, 3, 7, 64] {
                let mut levels = g.levels.clone();
                for l in &mut levels {
                    l.start.iter_mut().for_each(|v| *v = 0);
                    l.sorted.clear();
                }
                sort_into_cells(&mut levels, &g.level_of, &g.cell_of, pieces);
                for (l, (start, sorted)) in levels.iter().zip(&want) {
                    assert_eq!(&l.start, start, "{pieces} pieces, h {hs:?}");
                    assert_eq!(&l.sorted, sorted, "{pieces} pieces, h {hs:?}");
                }
            }
        }
    }

    #[test]
    fn levels_group_similar_smoothing_lengths() {
        assert_eq!(level_hs(&[0.375, 0.75, 0.375]), vec![0.375, 0.75]);
        assert_eq!(level_hs(&[1.0, 1.2, 1.5]), vec![1.5]);
        assert_eq!(level_hs(&[1.0, 1.6]), vec![1.0, 1.6]);
        // A span beyond MAX_SPAN folds everything into one grid.
        assert_eq!(level_hs(&[0.01, 1.0]), vec![1.0]);
        // Many particles (found in parallel pieces), with 3 and with 70 distinct values (each
        // piece holding fewer than 65): the levels of the distinct values alone.
        for (k, step) in [(3, 1.0), (70, 0.01)] {
            let few: Vec<f64> = (0..k).map(|i| 1.0 + step * i as f64).collect();
            let many: Vec<f64> = (0..200_000).map(|i| few[(i / 1000) % k]).collect();
            assert_eq!(level_hs(&many), level_hs(&few), "{k} distinct");
        }
        assert_eq!(level_hs(&[1.0, 2.0, 3.0]), vec![1.0, 3.0]);
    }
}
