//! How far the machine's own speed moved while a benchmark ran. A fixed reference workload
//! (clipping the same polygon pairs, the engine's hot loop, on this thread, from the cache) is
//! timed before every measurement that [`fastest_rounds_of`](super::fastest_rounds_of) takes,
//! and before and after a whole test; its fastest and slowest times say how much of a ratio
//! between two figures taken at different moments can be the machine's rather than the
//! code's. On a shared virtual machine the spread can reach tens of per cent within minutes.

use std::hint::black_box;
use std::sync::Mutex;
use std::time::Instant;

use glam::DVec2;

use crate::sim::geometry::OverlapScratch;

/// Every reference time seen by this process, ms.
static SEEN: Mutex<Vec<f64>> = Mutex::new(Vec::new());

/// Pairs of polygons the reference clips, and passes over them (about a millisecond).
const PAIRS: usize = 64;
const PASSES: usize = 100;

/// Times the reference workload once and keeps its time for [`sentence`].
pub fn probe() {
    let pairs = reference_pairs();
    let mut clipper = OverlapScratch::default();
    let started = Instant::now();
    for _ in 0..PASSES {
        for (subject, clip) in &pairs {
            black_box(clipper.convex_overlap(black_box(subject), clip));
        }
    }
    let millis = started.elapsed().as_secs_f64() * 1e3;
    if let Ok(mut seen) = SEEN.lock() {
        seen.push(millis);
    }
}

/// The report's sentence on the reference times this process has seen, if any.
pub fn sentence() -> Option<String> {
    SEEN.lock().ok().and_then(|seen| describe(&seen))
}

/// The sentence on `millis`, the reference times seen: the fastest, the median and the
/// slowest, and how much slower the slowest was than the fastest.
fn describe(millis: &[f64]) -> Option<String> {
    let mut sorted: Vec<f64> = millis.iter().copied().filter(|t| t.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let (&fastest, &slowest) = (sorted.first()?, sorted.last()?);
    let median = sorted[sorted.len() / 2];
    Some(format!(
        "The machine's speed during this run: a fixed reference workload ({PASSES} × {PAIRS} \
         polygon clippings on one thread, timed before each of the {} measurements) took \
         {fastest:.3} ms at its fastest, {median:.3} ms at the median and {slowest:.3} ms at its \
         slowest, {:.0} % longer than its fastest, so a ratio of two figures taken at different \
         moments of this run can owe that much to the machine.",
        sorted.len(),
        100.0 * (slowest / fastest - 1.0)
    ))
}

/// Overlapping pairs of hexagons of 1 cm, each turned by its own angle: the same every time.
fn reference_pairs() -> Vec<(Vec<DVec2>, Vec<DVec2>)> {
    let hexagon = |centre: DVec2, turn: f64| -> Vec<DVec2> {
        (0..6)
            .map(|k| {
                centre + DVec2::from_angle(turn + k as f64 * std::f64::consts::FRAC_PI_3) * 0.005
            })
            .collect()
    };
    (0..PAIRS)
        .map(|k| {
            let t = k as f64 / PAIRS as f64;
            let offset = DVec2::from_angle(t * std::f64::consts::TAU) * (0.004 + 0.003 * t);
            (hexagon(DVec2::ZERO, 0.3 * t), hexagon(offset, 1.1 * t))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sentence gives the fastest, median and slowest time and the slowest's excess over
    /// the fastest (1.0, 1.1 and 1.5 ms: 50 % longer); no times, no sentence.
    #[test]
    fn the_sentence_gives_the_spread_of_the_reference_times() {
        let text = describe(&[1.5, 1.0, 1.1]).expect("a sentence");
        assert!(text.contains("each of the 3 measurements"), "{text}");
        assert!(
            text.contains("1.000 ms at its fastest, 1.100 ms at the median and 1.500 ms"),
            "{text}"
        );
        assert!(text.contains("50 % longer"), "{text}");
        assert_eq!(describe(&[]), None);
    }

    /// The reference pairs overlap (so that the workload clips whole overlaps, like a contact),
    /// and a probe is kept.
    #[test]
    fn the_reference_clips_overlapping_pairs_and_is_kept() {
        let pairs = reference_pairs();
        let mut clipper = OverlapScratch::default();
        assert!(
            pairs
                .iter()
                .all(|(s, c)| clipper.convex_overlap(s, c).is_some())
        );
        probe();
        assert!(SEEN.lock().expect("the times").iter().any(|&t| t > 0.0));
    }
}
