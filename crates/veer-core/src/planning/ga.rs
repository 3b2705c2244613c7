//! The improved genetic algorithm with simulated annealing (DESIGN §5.2, article §5).
//!
//! The exact scheme, per generation g of G:
//! 1. Score: best, mean → convergence curve. Stop on the generation limit, a stall (best not
//!    improved by more than 0.01 % of itself for `stall_generations`), the time budget or the
//!    deadline.
//! 2. Temperature T_g = T₀ · 10^(−4g/G): cools by four decades over the run.
//! 3. Elitism: the best E = max(1, N/20) individuals pass unchanged.
//! 4. The rest come in pairs from binary tournaments. Adaptive rates (Srinivas–Patnaik):
//!    with f′ the better parent's cost, p_c = p_c⁰·(½ + ½·(f′ − f_best)/(f_avg − f_best))
//!    when f′ < f_avg, else p_c⁰; p_m likewise between p_m⁰/10 and p_m⁰ — the closer a parent
//!    is to the best, the less it is disturbed.
//!    Binary coding: single-point crossover on the concatenated 16-bit codes, mutation flips
//!    one random bit of one random gene (and of each other gene with probability 1/L).
//!    Real coding: blend crossover (BLX-0.25), Gaussian mutation of log-uniform width
//!    (0.3 … 3·10⁻⁵ of the box), the real-valued analogue of a random bit flip.
//! 5. Metropolis acceptance: a child worse than the parent it replaces is kept with
//!    probability exp(−Δ/T_g), Δ the cost increase in basis points (0.01 %) of the best cost
//!    (so at T₀ = 1000 a child 10 % worse survives with probability 1/e); otherwise
//!    the parent survives.
//! 6. SA refinement of the elite: max(1, sa_iterations/10) Metropolis steps at T_g that
//!    perturb one gene of the best individual by a Gaussian step scaled by √(T_g/T₀); the
//!    best point visited replaces the elite if it is better.
//!
//! All randomness comes from the caller's seeded generator; buffers are allocated once.

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;

use super::cost::{Evaluation, LocalProblem, UNSAFE_OFFSET};
use crate::math::{Real, Vec2};

/// How a chromosome encodes coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// Fixed-point bits per coordinate, as the article's Sheffield toolbox.
    Binary,
    /// Floating-point genes.
    Real,
}

/// GA settings (DESIGN §5.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaParams {
    /// Individuals per generation.
    pub population: usize,
    /// Generation limit.
    pub generations: u32,
    /// Initial crossover rate p_c.
    pub crossover_rate: Real,
    /// Initial mutation rate p_m.
    pub mutation_rate: Real,
    /// Simulated-annealing budget (see the module docs for how it is spent).
    pub sa_iterations: u32,
    /// Initial annealing temperature T₀.
    pub sa_temperature: Real,
    /// Chromosome coding.
    pub encoding: Encoding,
    /// Stop after this many generations without improvement (`None`: never).
    pub stall_generations: Option<u32>,
    /// Once the best is safe, stop after this many instead, when fewer.
    pub safe_stall_generations: Option<u32>,
}

impl GaParams {
    /// The `paper` preset, exactly as DESIGN §5.2 gives it.
    #[must_use]
    pub fn paper() -> Self {
        GaParams {
            population: 40,
            generations: 1000,
            crossover_rate: 0.9,
            mutation_rate: 0.2,
            sa_iterations: 100,
            sa_temperature: 1000.0,
            encoding: Encoding::Binary,
            stall_generations: None,
            safe_stall_generations: None,
        }
    }

    /// The default preset, chosen by measurement on the moving-obstacle scenarios (seeds 1–8,
    /// release build): binary coding escapes the operator's basin more often than real coding
    /// (accelerating scenario: mean length 24.75 vs 25.10–25.46 for real coding with populations
    /// 20–30), and population 20 with a stall stop after 60 generations costs about 90 ms
    /// against `paper`'s 250 ms, for a mean length within 1.6 % of `paper`'s. On static
    /// obstacles all settings tried give the same path.
    #[must_use]
    pub fn default_preset() -> Self {
        GaParams {
            population: 20,
            generations: 400,
            crossover_rate: 0.9,
            mutation_rate: 0.2,
            sa_iterations: 100,
            sa_temperature: 1000.0,
            encoding: Encoding::Binary,
            stall_generations: Some(60),
            safe_stall_generations: None,
        }
    }
}

/// Whether a child costing `c` replaces a parent costing `parent`: always when it is no
/// worse, otherwise with the annealing's chance e^(−Δ/T), Δ = 10⁴·(c − parent)/`scale`,
/// from one draw taken the first time a worse cost is seen. The chance falls with `c`, so
/// a bound the closure refuses refuses the cost too.
fn acceptance<R: Rng>(
    parent: Real,
    temperature: Real,
    scale: Real,
    rng: &mut R,
) -> impl FnMut(Real) -> bool + '_ {
    let mut draw: Option<Real> = None;
    move |c: Real| {
        if c <= parent {
            return true;
        }
        let delta = 1.0e4 * (c - parent) / scale;
        temperature > 0.0
            && *draw.get_or_insert_with(|| rng.random::<Real>()) < (-delta / temperature).exp()
    }
}

/// Why the GA stopped (DESIGN §5.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The generation limit was reached.
    Generations,
    /// The best cost stalled.
    Stall,
    /// The request's time budget ran out.
    TimeBudget,
    /// The request's deadline passed or it was cancelled.
    Deadline,
}

/// Best and mean cost of one generation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerationStat {
    /// Generation number, from 0 (the initial population).
    pub generation: u32,
    /// Best cost.
    pub best: Real,
    /// Mean cost.
    pub mean: Real,
}

/// The GA's answer.
#[derive(Debug, Clone, PartialEq)]
pub struct GaOutcome {
    /// The best individual's waypoints.
    pub waypoints: Vec<Vec2>,
    /// Its score.
    pub evaluation: Evaluation,
    /// One entry per generation run.
    pub curve: Vec<GenerationStat>,
    /// First generation within 0.1 % of the final best.
    pub converged_at: u32,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// Cost evaluations made.
    pub evaluations: u64,
}

/// An improvement of the best cost smaller than this fraction does not reset the stall
/// count: the binary coding keeps finding tiny gains long after the path has settled
/// (`converged_at` uses 0.1 %).
const STALL_TOLERANCE: Real = 1e-4;

const BITS: u32 = 16;
const CODE_MAX: Real = ((1u32 << BITS) - 1) as Real;

/// Decodes normalised genes into waypoints inside the problem's bounds.
fn decode(problem: &LocalProblem<'_>, genes: &[Real], out: &mut [Vec2]) {
    let b = &problem.bounds;
    let size = b.max - b.min;
    for (w, g) in out.iter_mut().zip(genes.chunks_exact(2)) {
        *w = Vec2::new(b.min.x + g[0] * size.x, b.min.y + g[1] * size.y);
    }
}

/// Encodes waypoints as normalised genes (quantised for binary coding).
fn encode(problem: &LocalProblem<'_>, points: &[Vec2], encoding: Encoding, out: &mut [Real]) {
    let b = &problem.bounds;
    let size = b.max - b.min;
    for (g, p) in out.chunks_exact_mut(2).zip(points) {
        g[0] = ((p.x - b.min.x) / size.x).clamp(0.0, 1.0);
        g[1] = ((p.y - b.min.y) / size.y).clamp(0.0, 1.0);
    }
    if encoding == Encoding::Binary {
        for g in out.iter_mut() {
            *g = quantise(*g);
        }
    }
}

#[inline]
fn quantise(g: Real) -> Real {
    (g.clamp(0.0, 1.0) * CODE_MAX).round() / CODE_MAX
}

#[inline]
fn code(g: Real) -> u32 {
    (g.clamp(0.0, 1.0) * CODE_MAX).round() as u32
}

#[inline]
fn from_code(c: u32) -> Real {
    Real::from(c) / CODE_MAX
}

fn normal(rng: &mut impl Rng) -> Real {
    rng.sample::<Real, _>(StandardNormal)
}

/// Runs the GA from `seeds` (each exactly `n` waypoints). `stop` is polled once per
/// generation and returns why to stop early, if it should.
pub fn run<R: Rng>(
    problem: &LocalProblem<'_>,
    seeds: &[Vec<Vec2>],
    n: usize,
    params: &GaParams,
    rng: &mut R,
    mut stop: impl FnMut() -> Option<StopReason>,
) -> GaOutcome {
    let len = 2 * n;
    let pop = params.population.max(2);
    let mut genes = vec![0.0; pop * len];
    let mut costs = vec![0.0; pop];
    let mut next_genes = vec![0.0; pop * len];
    let mut next_costs = vec![0.0; pop];
    let mut points = vec![Vec2::zeros(); n];
    let mut scratch = vec![0.0; len];
    let mut evaluations: u64 = 0;

    let score = |g: &[Real], points: &mut [Vec2], evaluations: &mut u64| {
        decode(problem, g, points);
        *evaluations += 1;
        problem.evaluate(points).cost
    };

    // Initial population: the operator's seeds, individuals scattered around them, around
    // the straight line P → Q, and uniformly at random (DESIGN §5.2, article §4's last paragraph).
    let straight: Vec<Vec2> = (1..=n)
        .map(|i| problem.p + (problem.q - problem.p) * (i as Real / (n + 1) as Real))
        .collect();
    let mut base = vec![0.0; len];
    for i in 0..pop {
        let ind = &mut genes[i * len..(i + 1) * len];
        if i < seeds.len() {
            encode(problem, &seeds[i], params.encoding, ind);
        } else {
            let kind = rng.random::<Real>();
            if kind < 0.2 {
                for g in ind.iter_mut() {
                    *g = rng.random::<Real>();
                }
            } else {
                let source = if kind < 0.4 || seeds.is_empty() {
                    &straight
                } else {
                    &seeds[i % seeds.len()]
                };
                encode(problem, source, Encoding::Real, &mut base);
                let spread = 0.02 + 0.08 * rng.random::<Real>();
                for (g, b0) in ind.iter_mut().zip(&base) {
                    *g = (b0 + spread * normal(rng)).clamp(0.0, 1.0);
                }
            }
            if params.encoding == Encoding::Binary {
                for g in ind.iter_mut() {
                    *g = quantise(*g);
                }
            }
        }
        costs[i] = score(ind, &mut points, &mut evaluations);
    }

    let elites = (pop / 20).max(1);
    let sa_steps = (params.sa_iterations / 10).max(1);
    let generations = params.generations.max(1);
    let mut curve: Vec<GenerationStat> = Vec::with_capacity(generations as usize);
    let mut stop_reason = StopReason::Generations;
    let mut best_so_far = Real::INFINITY;
    let mut last_improvement = 0u32;
    let mut order: Vec<usize> = (0..pop).collect();

    for g in 0..generations {
        let (_, best) = costs
            .iter()
            .copied()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, Real::INFINITY));
        let mean = costs.iter().sum::<Real>() / pop as Real;
        curve.push(GenerationStat {
            generation: g,
            best,
            mean,
        });
        if g == 0 || best < best_so_far - STALL_TOLERANCE * best_so_far.abs().max(1e-9) {
            best_so_far = best;
            last_improvement = g;
        }
        if g + 1 == generations {
            break;
        }
        let stall = match params.safe_stall_generations {
            Some(s) if best < UNSAFE_OFFSET => {
                Some(params.stall_generations.map_or(s, |t| t.min(s)))
            }
            _ => params.stall_generations,
        };
        if let Some(stall) = stall
            && g - last_improvement >= stall
        {
            stop_reason = StopReason::Stall;
            break;
        }
        if let Some(reason) = stop() {
            stop_reason = reason;
            break;
        }

        let progress = Real::from(g) / Real::from(generations);
        let temperature = params.sa_temperature * (10.0 as Real).powf(-4.0 * progress);
        let scale = best.abs().max(1e-9);
        // Scores a child against the cost it would replace, only as far as needed to tell
        // whether it is kept: its cost if so.
        let mut kept = |genes: &[Real], points: &mut [Vec2], parent: Real, rng: &mut R| {
            decode(problem, genes, points);
            evaluations += 1;
            problem.evaluate_kept(points, acceptance(parent, temperature, scale, rng))
        };

        // Elitism.
        order.sort_unstable_by(|a, b| costs[*a].total_cmp(&costs[*b]));
        for (slot, idx) in order.iter().take(elites).enumerate() {
            next_genes[slot * len..(slot + 1) * len]
                .copy_from_slice(&genes[idx * len..(idx + 1) * len]);
            next_costs[slot] = costs[*idx];
        }

        let f_avg = mean;
        let adaptive = |f_parent: Real, max_rate: Real, min_rate: Real| {
            if f_parent < f_avg && f_avg > best {
                min_rate + (max_rate - min_rate) * (f_parent - best) / (f_avg - best)
            } else {
                max_rate
            }
        };

        let mut slot = elites;
        while slot < pop {
            let pick = |rng: &mut dyn FnMut() -> usize| {
                let (a, b) = (rng(), rng());
                if costs[a] <= costs[b] { a } else { b }
            };
            let mut ridx = || rng.random_range(0..pop);
            let p1 = pick(&mut ridx);
            let p2 = pick(&mut ridx);
            let f_better = costs[p1].min(costs[p2]);
            let pc = adaptive(f_better, params.crossover_rate, 0.5 * params.crossover_rate);
            let (c1, rest) = next_genes[slot * len..].split_at_mut(len);
            let has_second = slot + 1 < pop;
            let c2: &mut [Real] = if has_second {
                &mut rest[..len]
            } else {
                &mut scratch
            };
            c1.copy_from_slice(&genes[p1 * len..(p1 + 1) * len]);
            c2.copy_from_slice(&genes[p2 * len..(p2 + 1) * len]);
            if rng.random::<Real>() < pc {
                crossover(c1, c2, params.encoding, rng);
            }
            for (child, parent) in [(&mut *c1, p1), (&mut *c2, p2)] {
                let pm = adaptive(
                    costs[parent],
                    params.mutation_rate,
                    0.1 * params.mutation_rate,
                );
                if rng.random::<Real>() < pm {
                    mutate(child, params.encoding, rng);
                }
            }
            // A child equal to its parent (no crossover or mutation took) has its parent's
            // cost; it is accepted without a random draw, so skipping the score changes
            // nothing but the work done.
            let f1 = if *c1 == genes[p1 * len..(p1 + 1) * len] {
                Some(costs[p1])
            } else {
                kept(c1, &mut points, costs[p1], rng)
            };
            if let Some(f1) = f1 {
                next_costs[slot] = f1;
            } else {
                c1.copy_from_slice(&genes[p1 * len..(p1 + 1) * len]);
                next_costs[slot] = costs[p1];
            }
            if has_second {
                let f2 = if *c2 == genes[p2 * len..(p2 + 1) * len] {
                    Some(costs[p2])
                } else {
                    kept(c2, &mut points, costs[p2], rng)
                };
                if let Some(f2) = f2 {
                    next_costs[slot + 1] = f2;
                } else {
                    c2.copy_from_slice(&genes[p2 * len..(p2 + 1) * len]);
                    next_costs[slot + 1] = costs[p2];
                }
            }
            slot += 2;
        }

        // SA refinement of the elite (slot 0 holds the best).
        let sigma = 0.02 * (temperature / params.sa_temperature).sqrt() + 2e-5;
        let mut current = next_costs[0];
        let mut best_visit = current;
        base.copy_from_slice(&next_genes[..len]);
        scratch.copy_from_slice(&next_genes[..len]);
        for _ in 0..sa_steps {
            let gi = rng.random_range(0..len);
            let old = scratch[gi];
            let mut proposal = (old + sigma * normal(rng)).clamp(0.0, 1.0);
            if params.encoding == Encoding::Binary {
                proposal = quantise(proposal);
            }
            scratch[gi] = proposal;
            let f = if proposal == old {
                Some(current)
            } else {
                kept(&scratch, &mut points, current, rng)
            };
            if let Some(f) = f {
                current = f;
                if f < best_visit {
                    best_visit = f;
                    base.copy_from_slice(&scratch);
                }
            } else {
                scratch[gi] = old;
            }
        }
        if best_visit < next_costs[0] {
            next_genes[..len].copy_from_slice(&base);
            next_costs[0] = best_visit;
        }

        std::mem::swap(&mut genes, &mut next_genes);
        std::mem::swap(&mut costs, &mut next_costs);
    }

    let (best_idx, _) = costs
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, Real::INFINITY));
    decode(
        problem,
        &genes[best_idx * len..(best_idx + 1) * len],
        &mut points,
    );
    let evaluation = problem.evaluate(&points);
    let final_best = curve.last().map_or(evaluation.cost, |s| s.best);
    let converged_at = curve
        .iter()
        .find(|s| s.best <= final_best + 1e-3 * final_best.abs())
        .map_or(0, |s| s.generation);
    GaOutcome {
        waypoints: points,
        evaluation,
        curve,
        converged_at,
        stop_reason,
        evaluations,
    }
}

fn crossover(a: &mut [Real], b: &mut [Real], encoding: Encoding, rng: &mut impl Rng) {
    match encoding {
        Encoding::Binary => {
            let total = a.len() as u32 * BITS;
            let cut = rng.random_range(1..total);
            let (gene, bit) = ((cut / BITS) as usize, cut % BITS);
            for i in gene + 1..a.len() {
                std::mem::swap(&mut a[i], &mut b[i]);
            }
            if bit > 0 {
                // Swap the low (BITS − bit) bits of the gene that holds the cut.
                let low_mask = (1u32 << (BITS - bit)) - 1;
                let (ca, cb) = (code(a[gene]), code(b[gene]));
                a[gene] = from_code((ca & !low_mask) | (cb & low_mask));
                b[gene] = from_code((cb & !low_mask) | (ca & low_mask));
            } else {
                std::mem::swap(&mut a[gene], &mut b[gene]);
            }
        }
        Encoding::Real => {
            for i in 0..a.len() {
                let lambda = -0.25 + 1.5 * rng.random::<Real>();
                let (x, y) = (a[i], b[i]);
                a[i] = (lambda * x + (1.0 - lambda) * y).clamp(0.0, 1.0);
                b[i] = ((1.0 - lambda) * x + lambda * y).clamp(0.0, 1.0);
            }
        }
    }
}

fn mutate(genes: &mut [Real], encoding: Encoding, rng: &mut impl Rng) {
    let len = genes.len();
    let forced = rng.random_range(0..len);
    for (i, g) in genes.iter_mut().enumerate() {
        if i != forced && rng.random::<Real>() >= 1.0 / len as Real {
            continue;
        }
        match encoding {
            Encoding::Binary => {
                let bit = rng.random_range(0..BITS);
                *g = from_code(code(*g) ^ (1 << bit));
            }
            Encoding::Real => {
                // Log-uniform step widths from 0.3 down to 3·10⁻⁵ of the box, like a random
                // bit flip of the binary coding: mostly small adjustments, sometimes a jump
                // to another basin.
                let width = 10f64.powf(-0.5 - 4.0 * rng.random::<Real>());
                *g = (*g + width * normal(rng)).clamp(0.0, 1.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::geometry::polyline::resample;
    use crate::math::Vec2;
    use crate::planning::operator::avoidance_detours;
    use crate::planning::testing;

    /// The GA over P = (4, 0), Q = (16, 0) past the 2 × 2 m box at (10, 0), seeded with the
    /// operator's detours as the planner seeds it.
    fn run_past_the_box(seed: u64, stop: impl FnMut() -> Option<StopReason>) -> GaOutcome {
        let input = testing::boxed(0.0, seed);
        let field = testing::field(&input, 120.0);
        let (p, q) = (Vec2::new(4.0, 0.0), Vec2::new(16.0, 0.0));
        let problem = testing::problem(&input, &field, p, q, 6.0);
        let (detours, _) = avoidance_detours(&problem);
        let n = 3;
        let seeds: Vec<Vec<Vec2>> = detours
            .iter()
            .map(|d| resample(&d.waypoints, p, q, n))
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        run(
            &problem,
            &seeds,
            n,
            &GaParams::default_preset(),
            &mut rng,
            stop,
        )
    }

    #[test]
    fn the_best_individual_passes_the_box_no_faster_than_the_straight_line() {
        let out = run_past_the_box(7, || None);
        assert!(out.evaluation.is_safe(), "{:?}", out.evaluation);
        // 12 m at 1 m/s is the least flight time from P to Q; the box forces more.
        assert!(out.evaluation.time > 12.0, "{}", out.evaluation.time);
        // Past the box's side plus the safety distance: |y| ≥ 1 + 0.5 somewhere.
        let widest = out.waypoints.iter().map(|w| w.y.abs()).fold(0.0, f64::max);
        assert!(widest >= 1.5 - 1e-6, "{widest}");
        assert_eq!(out.stop_reason, StopReason::Stall);
        assert_eq!(
            out.curve.len() as u32,
            out.curve.last().map_or(0, |g| g.generation + 1)
        );
        assert!(out.converged_at < out.curve.len() as u32);
    }

    #[test]
    fn the_same_seed_breeds_the_same_answer() {
        let (a, b) = (run_past_the_box(11, || None), run_past_the_box(11, || None));
        assert_eq!(a.waypoints, b.waypoints);
        assert_eq!(a.evaluations, b.evaluations);
    }

    #[test]
    fn a_stop_ends_the_run_after_the_generation_that_asked() {
        let mut polls = 0;
        let out = run_past_the_box(3, || {
            polls += 1;
            (polls >= 2).then_some(StopReason::TimeBudget)
        });
        assert_eq!(out.stop_reason, StopReason::TimeBudget);
        assert!(out.curve.len() <= 2, "{} generations", out.curve.len());
        // Even stopped early, the answer is the best of the seeds, which pass safely.
        assert!(out.evaluation.is_safe());
    }
}
