//! Uniform cell list with a counting sort and a half stencil.

use super::{within_skin, BroadPhase};
use crate::particles::Particles;

/// Uniform-grid broad phase. The cell edge is set by the *regular* particles (radius at most
/// `oversize_factor` × the median radius), so one large projectile does not inflate the cells;
/// oversized particles are tested against the cells their reach covers.
#[derive(Clone, Debug)]
pub struct CellList {
    /// Particles with radius above this multiple of the median radius are handled apart.
    pub oversize_factor: f64,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    oversized: Vec<u32>,
    radius_scratch: Vec<f64>,
}

impl Default for CellList {
    fn default() -> Self {
        Self::new()
    }
}

impl CellList {
    /// A cell list with `oversize_factor` = 2.
    pub fn new() -> Self {
        Self {
            oversize_factor: 2.0,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            sorted: Vec::new(),
            oversized: Vec::new(),
            radius_scratch: Vec::new(),
        }
    }
}

struct Grid {
    x0: f64,
    y0: f64,
    inv_h: f64,
    nx: usize,
    ny: usize,
}

impl Grid {
    #[inline]
    fn coords(&self, x: f64, y: f64) -> (usize, usize) {
        let cx = ((x - self.x0) * self.inv_h).max(0.0) as usize;
        let cy = ((y - self.y0) * self.inv_h).max(0.0) as usize;
        (cx.min(self.nx - 1), cy.min(self.ny - 1))
    }
}

impl BroadPhase for CellList {
    fn candidate_pairs(&mut self, p: &Particles, skin: f64, out: &mut Vec<[u32; 2]>) {
        let n = p.len();
        if n < 2 {
            return;
        }
        // Median radius decides which particles are oversized.
        self.radius_scratch.clear();
        self.radius_scratch.extend_from_slice(&p.radius);
        let mid = n / 2;
        let median = *self
            .radius_scratch
            .select_nth_unstable_by(mid, f64::total_cmp)
            .1;
        let limit = self.oversize_factor * median;
        self.oversized.clear();
        let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let mut r_max: f64 = 0.0;
        for i in 0..n {
            if p.radius[i] > limit {
                self.oversized.push(i as u32);
            } else {
                r_max = r_max.max(p.radius[i]);
                x_lo = x_lo.min(p.x[i]);
                x_hi = x_hi.max(p.x[i]);
                y_lo = y_lo.min(p.y[i]);
                y_hi = y_hi.max(p.y[i]);
            }
        }
        let regular = n - self.oversized.len();
        if regular > 0 {
            // Cell edge ≥ the largest regular reach; grown when particles are spread so thin that
            // the grid would have far more cells than particles, in area or along either axis
            // alone (a line of grains, or one grain flung far away): the grid never has more
            // than ≈ 3 (4n + 64) cells, whatever the positions.
            let reach = 2.0 * r_max + skin;
            let (width, height) = (x_hi - x_lo, y_hi - y_lo);
            let budget = 4.0 * regular as f64 + 64.0;
            let area = (width + reach) * (height + reach);
            let h = reach
                .max((area / budget).sqrt())
                .max(width / budget)
                .max(height / budget);
            // finite positions give a finite h; a non-finite one (never stored by a step, which
            // stops first) gets one cell
            let cells_along = |extent: f64| {
                let k = (extent / h).floor();
                if k.is_finite() && k >= 0.0 {
                    k.min(budget) as usize + 1
                } else {
                    1
                }
            };
            let grid = Grid {
                x0: x_lo,
                y0: y_lo,
                inv_h: 1.0 / h,
                nx: cells_along(width),
                ny: cells_along(height),
            };
            let cells = grid.nx * grid.ny;
            // Counting sort of the regular particles by cell.
            self.cell_of.clear();
            self.cell_of.resize(n, u32::MAX);
            self.cell_start.clear();
            self.cell_start.resize(cells + 1, 0);
            for i in 0..n {
                if p.radius[i] <= limit {
                    let (cx, cy) = grid.coords(p.x[i], p.y[i]);
                    let c = cy * grid.nx + cx;
                    self.cell_of[i] = c as u32;
                    self.cell_start[c + 1] += 1;
                }
            }
            for c in 0..cells {
                self.cell_start[c + 1] += self.cell_start[c];
            }
            self.sorted.clear();
            self.sorted.resize(regular, 0);
            let mut fill: Vec<u32> = self.cell_start[..cells].to_vec();
            for i in 0..n {
                let c = self.cell_of[i];
                if c != u32::MAX {
                    let slot = &mut fill[c as usize];
                    self.sorted[*slot as usize] = i as u32;
                    *slot += 1;
                }
            }
            // Half stencil: same cell (later entries), then E, NW, N, NE.
            let start = &self.cell_start;
            let sorted = &self.sorted;
            let push = |out: &mut Vec<[u32; 2]>, a: u32, b: u32| {
                if within_skin(p, a as usize, b as usize, skin) {
                    out.push([a.min(b), a.max(b)]);
                }
            };
            for cy in 0..grid.ny {
                for cx in 0..grid.nx {
                    let c = cy * grid.nx + cx;
                    let own = &sorted[start[c] as usize..start[c + 1] as usize];
                    for (k, &a) in own.iter().enumerate() {
                        for &b in &own[k + 1..] {
                            push(out, a, b);
                        }
                    }
                    let mut visit = |ox: isize, oy: isize| {
                        let nx = cx as isize + ox;
                        let ny = cy as isize + oy;
                        if nx < 0 || ny < 0 || nx >= grid.nx as isize || ny >= grid.ny as isize {
                            return;
                        }
                        let d = ny as usize * grid.nx + nx as usize;
                        let other = &sorted[start[d] as usize..start[d + 1] as usize];
                        for &a in own {
                            for &b in other {
                                push(out, a, b);
                            }
                        }
                    };
                    visit(1, 0);
                    visit(-1, 1);
                    visit(0, 1);
                    visit(1, 1);
                }
            }
            // Oversized against regular: scan the cells the oversized particle can reach.
            for &big in &self.oversized {
                let b = big as usize;
                let reach = p.radius[b] + r_max + skin;
                let (cx0, cy0) = grid.coords(p.x[b] - reach, p.y[b] - reach);
                let (cx1, cy1) = grid.coords(p.x[b] + reach, p.y[b] + reach);
                for cy in cy0..=cy1 {
                    for cx in cx0..=cx1 {
                        let c = cy * grid.nx + cx;
                        for &a in &sorted[start[c] as usize..start[c + 1] as usize] {
                            push(out, a, big);
                        }
                    }
                }
            }
        }
        // Oversized against oversized: brute force (there are few).
        for (k, &a) in self.oversized.iter().enumerate() {
            for &b in &self.oversized[k + 1..] {
                if within_skin(p, a as usize, b as usize, skin) {
                    out.push([a.min(b), a.max(b)]);
                }
            }
        }
    }

    fn name(&self) -> &'static str {
        "cell list"
    }
}
