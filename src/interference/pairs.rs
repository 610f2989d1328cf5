//! Every span–span squared distance of one pose, four pairs at a time.
//!
//! The spans are stored as structure-of-arrays blocks of four; row i of the pair table is
//! computed against whole blocks (from the block holding i + 1), so the loop body is the same
//! closed form as [`Span::distance_squared`] on four lanes. The compiler vectorises it: SSE2
//! (two lanes) everywhere, AVX2 (four lanes) where the CPU has it, and AVX-512VL (four lanes,
//! 32 registers: no spills), chosen once at run time.
//! No FMA: Rust never contracts `a·b + c`, so both paths give the same bits as the scalar form.

use nalgebra::Vector3;

use super::segment::{Span, DEGENERATE};
pub use crate::shapes::tree::Kernel;

/// Lanes of a block.
pub const LANES: usize = 4;
type Block = [f64; LANES];

/// Four spans, structure of arrays.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct Four {
    px: Block,
    py: Block,
    pz: Block,
    dx: Block,
    dy: Block,
    dz: Block,
    dd: Block,
    inv_dd: Block,
}

/// Padding lanes: unit segments at the origin (finite lanes, results never read).
const PADDING: Four = Four {
    px: [0.0; LANES],
    py: [0.0; LANES],
    pz: [0.0; LANES],
    dx: [1.0; LANES],
    dy: [0.0; LANES],
    dz: [0.0; LANES],
    dd: [1.0; LANES],
    inv_dd: [1.0; LANES],
};

/// The spans of one pose in blocks of [`LANES`], and the pair table.
#[derive(Clone, Debug)]
pub struct SpanBlocks {
    n: usize,
    blocks: Vec<Four>,
    /// Some span is (nearly) a point: the scalar form handles it.
    degenerate: bool,
    /// n rows of `blocks.len()` blocks: lane j of a row i is the squared distance of spans i
    /// and j, for j > i; lanes j ≤ i are stale.
    table: Vec<Block>,
    kernel: Kernel,
}

impl SpanBlocks {
    /// Room for `n` spans.
    pub fn new(n: usize) -> SpanBlocks {
        let blocks = n.div_ceil(LANES);
        SpanBlocks {
            n,
            blocks: vec![PADDING; blocks],
            degenerate: false,
            table: vec![[f64::INFINITY; LANES]; n * blocks],
            kernel: Kernel::detect(),
        }
    }

    /// The same table computed with `kernel`, one this CPU has.
    #[cfg(test)]
    fn with_kernel(mut self, kernel: Kernel) -> SpanBlocks {
        let best = Kernel::detect();
        let rank = |k: Kernel| {
            [Kernel::Portable, Kernel::Avx2, Kernel::Avx512]
                .iter()
                .position(|x| *x == k)
        };
        assert!(rank(kernel) <= rank(best), "{kernel:?} on a CPU with {best:?}");
        self.kernel = kernel;
        self
    }

    /// Stores `spans` (exactly n of them).
    pub fn load(&mut self, spans: &[Span]) {
        self.degenerate = false;
        for (i, s) in spans.iter().enumerate().take(self.n) {
            let (b, l) = (&mut self.blocks[i / LANES], i % LANES);
            b.px[l] = s.p.x;
            b.py[l] = s.p.y;
            b.pz[l] = s.p.z;
            b.dx[l] = s.d.x;
            b.dy[l] = s.d.y;
            b.dz[l] = s.d.z;
            b.dd[l] = s.dd;
            b.inv_dd[l] = s.inv_dd;
            self.degenerate |= s.dd <= DEGENERATE;
        }
    }

    /// The squared distance of spans i < j from the table (after [`fill_row`](Self::fill_row)).
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.table[i * self.blocks.len() + j / LANES][j % LANES]
    }

    /// Fills row `i` of the table (the pairs (i, j), j > i) from the loaded spans; returns
    /// the least of them (inf for the last row).
    pub fn fill_row(&mut self, i: usize, spans: &[Span]) -> f64 {
        if i >= self.n {
            return f64::INFINITY;
        }
        if self.degenerate {
            let width = self.blocks.len();
            let mut least = f64::INFINITY;
            for (j, v) in spans.iter().enumerate().take(self.n).skip(i + 1) {
                let d2 = spans[i].distance_squared(v);
                self.table[i * width + j / LANES][j % LANES] = d2;
                least = least.min(d2);
            }
            return least;
        }
        match self.kernel {
            // SAFETY: `kernel` is what `Kernel::detect` found this CPU to have.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { fill_row_avx512(self, i) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { fill_row_avx2(self, i) },
            _ => fill_row_portable(self, i),
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,avx512f,avx512vl")]
fn fill_row_avx512(blocks: &mut SpanBlocks, i: usize) -> f64 {
    fill_row_lanes(blocks, i)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
fn fill_row_avx2(blocks: &mut SpanBlocks, i: usize) -> f64 {
    fill_row_lanes(blocks, i)
}

fn fill_row_portable(blocks: &mut SpanBlocks, i: usize) -> f64 {
    fill_row_lanes(blocks, i)
}

#[inline(always)]
fn clamp01(x: f64) -> f64 {
    x.clamp(0.0, 1.0)
}

/// The least squared distance from `span` to the edges (a, b), (b, c), (c, a) of a triangle,
/// the three in one block; the scalar form where an edge or the span is (nearly) a point.
/// Bit for bit `span.distance_squared(&Span::new(a, b))` and the others.
pub fn edges_distance_squared(
    kernel: Kernel,
    span: &Span,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> f64 {
    match kernel {
        // SAFETY: `kernel` is what `Kernel::detect` found this CPU to have.
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx512 => unsafe { edges_avx512(span, a, b, c) },
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx2 => unsafe { edges_avx2(span, a, b, c) },
        _ => edges_lanes(span, a, b, c),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,avx512f,avx512vl")]
fn edges_avx512(span: &Span, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    edges_lanes(span, a, b, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
fn edges_avx2(span: &Span, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    edges_lanes(span, a, b, c)
}

#[inline(always)]
fn edges_lanes(span: &Span, a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    let starts = [a, b, c, a];
    let ends = [b, c, a, b];
    let mut four = PADDING;
    let mut degenerate = span.dd <= DEGENERATE;
    for l in 0..LANES {
        let (s, e) = (starts[l], ends[l]);
        let d = [e.x - s.x, e.y - s.y, e.z - s.z];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        four.px[l] = s.x;
        four.py[l] = s.y;
        four.pz[l] = s.z;
        four.dx[l] = d[0];
        four.dy[l] = d[1];
        four.dz[l] = d[2];
        four.dd[l] = dd;
        four.inv_dd[l] = if dd > DEGENERATE { 1.0 / dd } else { 0.0 };
        degenerate |= dd <= DEGENERATE;
    }
    if degenerate {
        return span
            .distance_squared(&Span::new(a, b))
            .min(span.distance_squared(&Span::new(b, c)))
            .min(span.distance_squared(&Span::new(c, a)));
    }
    let u = [
        span.p.x,
        span.p.y,
        span.p.z,
        span.d.x,
        span.d.y,
        span.d.z,
        span.dd,
        span.inv_dd,
    ];
    let d2 = four_distances_squared(&u, &four);
    d2[0].min(d2[1]).min(d2[2])
}

/// Row i against the blocks from the one holding i + 1; the least over the lanes j, i < j < n.
#[inline(always)]
fn fill_row_lanes(s: &mut SpanBlocks, i: usize) -> f64 {
    let (n, width) = (s.n, s.blocks.len());
    let (b, l) = (&s.blocks[i / LANES], i % LANES);
    let u = [
        b.px[l],
        b.py[l],
        b.pz[l],
        b.dx[l],
        b.dy[l],
        b.dz[l],
        b.dd[l],
        b.inv_dd[l],
    ];
    let first = (i + 1) / LANES;
    let row = &mut s.table[i * width..(i + 1) * width];
    let mut least = [f64::INFINITY; LANES];
    for (k, (out, v)) in row[first..].iter_mut().zip(&s.blocks[first..]).enumerate() {
        *out = four_distances_squared(&u, v);
        for (lane, (m, d2)) in least.iter_mut().zip(out.iter()).enumerate() {
            let j = (first + k) * LANES + lane;
            *m = m.min(if j > i && j < n { *d2 } else { f64::INFINITY });
        }
    }
    least.iter().fold(f64::INFINITY, |a, &b| a.min(b))
}

/// [`Span::distance_squared`] of span `u` (p, d, d·d, 1/d·d) against four spans, lane by lane.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // one lane index into eleven arrays
fn four_distances_squared(u: &[f64; 8], v: &Four) -> Block {
    let [upx, upy, upz, udx, udy, udz, udd, uinv] = *u;
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        let (rx, ry, rz) = (upx - v.px[l], upy - v.py[l], upz - v.pz[l]);
        let f = v.dx[l] * rx + v.dy[l] * ry + v.dz[l] * rz;
        let c = udx * rx + udy * ry + udz * rz;
        let bb = udx * v.dx[l] + udy * v.dy[l] + udz * v.dz[l];
        let denom = udd * v.dd[l] - bb * bb;
        let s0 = clamp01((bb * f - c * v.dd[l]) / denom);
        let s0 = if denom > 0.0 { s0 } else { 0.0 };
        let t = clamp01((bb * s0 + f) * v.inv_dd[l]);
        let s1 = clamp01((bb * t - c) * uinv);
        let wx = rx + udx * s1 - v.dx[l] * t;
        let wy = ry + udy * s1 - v.dy[l] * t;
        let wz = rz + udz * s1 - v.dz[l] * t;
        out[l] = wx * wx + wy * wy + wz * wz;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use proptest::prelude::*;

    /// The kernels this CPU can run.
    fn kernels() -> Vec<Kernel> {
        match Kernel::detect() {
            Kernel::Avx512 => vec![Kernel::Portable, Kernel::Avx2, Kernel::Avx512],
            Kernel::Avx2 => vec![Kernel::Portable, Kernel::Avx2],
            Kernel::Portable => vec![Kernel::Portable],
        }
    }

    /// Every kernel this CPU can run gives the scalar form's bits, and the row's least.
    fn check(spans: &[Span]) {
        for kernel in kernels() {
            let mut blocks = SpanBlocks::new(spans.len()).with_kernel(kernel);
            blocks.load(spans);
            for i in 0..spans.len() {
                let least = blocks.fill_row(i, spans);
                let expected = (i + 1..spans.len())
                    .map(|j| spans[i].distance_squared(&spans[j]))
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(least.to_bits(), expected.to_bits(), "{kernel:?} row {i}");
                for j in i + 1..spans.len() {
                    let scalar = spans[i].distance_squared(&spans[j]);
                    assert_eq!(blocks.get(i, j).to_bits(), scalar.to_bits(), "{kernel:?} ({i}, {j})");
                }
            }
        }
    }

    proptest! {
        /// The three edges at once: bit for bit the scalar form, with every kernel.
        #[test]
        fn edges_equal_the_scalar_form(c in prop::collection::vec(-2.0f64..2.0, 15), kind in 0usize..3) {
            let v = |k: usize| Vector3::new(c[3 * k], c[3 * k + 1], c[3 * k + 2]);
            let (p, q, a, mut b, t) = (v(0), v(1), v(2), v(3), v(4));
            if kind == 1 {
                b = a; // a point edge: the scalar path
            }
            let span = Span::new(&p, &if kind == 2 { p } else { q });
            let scalar = span
                .distance_squared(&Span::new(&a, &b))
                .min(span.distance_squared(&Span::new(&b, &t)))
                .min(span.distance_squared(&Span::new(&t, &a)));
            for kernel in kernels() {
                prop_assert_eq!(edges_distance_squared(kernel, &span, &a, &b, &t).to_bits(), scalar.to_bits());
            }
        }

        /// Bit for bit the scalar form, on every n (padding) and with parallel and point spans.
        #[test]
        fn rows_equal_the_scalar_form(n in 1usize..11, c in prop::collection::vec(-2.0f64..2.0, 66), kind in 0usize..3) {
            let spans: Vec<Span> = (0..n)
                .map(|i| {
                    let p = Vector3::new(c[6 * i], c[6 * i + 1], c[6 * i + 2]);
                    let d = Vector3::new(c[6 * i + 3], c[6 * i + 4], c[6 * i + 5]);
                    let d = match kind {
                        1 => Vector3::new(1.0, 2.0, -0.5) * d.x, // all parallel
                        2 if i == n / 2 => Vector3::zeros(),     // one point
                        _ => d,
                    };
                    Span::new(&p, &(p + d))
                })
                .collect();
            check(&spans);
        }
    }
}
