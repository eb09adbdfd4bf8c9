//! How a step uses the threads of the current rayon pool (with the `parallel` feature): the
//! step itself runs on a thread of the pool ([`on_pool`]), and its loops over bodies and pairs
//! are split into chunks kept in order ([`map_zipped_in_order_into`], [`first_in_order`]) or that write
//! only their own items ([`for_each_zipped`], [`for_each_indexed`]), so that every result,
//! and every sum taken over it, is the same whatever the thread count.
//!
//! Work is only handed to the pool when it makes at least two chunks, and a chunk is sized by
//! what one item of its loop costs: handing a chunk to another thread costs more than a loop
//! of a few hundred cheap items takes (`crumble bench pile` shows it phase by phase). While a
//! step runs, the pool's other threads look for its chunks without sleeping ([`on_pool`]).

/// Items per chunk of the narrow phase (one polygon clipping, ~0.1–0.2 µs, per candidate
/// pair), and of the broad phase's pair search (a grid lookup per box).
pub const PAIR_CHUNK: usize = 256;

/// Items per chunk of a loop over bodies with a few ns of work each (wall contacts,
/// velocities). Such a loop mostly moves memory: in finer chunks (2048) two threads lost
/// more moving its data between their caches than they gained (`bench scale`).
pub const BODY_CHUNK: usize = 8192;

/// Bodies per chunk of a loop with some tens of ns of work each (a body's world vertices
/// and bounding box: a sine and cosine, a rotation per vertex).
pub const GEOMETRY_CHUNK: usize = 512;

/// Items per chunk of an ordered search ([`first_in_order`]: a check or two per item, each
/// reading the bodies it names). Split from 2 × 2048 items, the stability checks of 20,000
/// sub-particles ran at a third of their one-thread speed on two threads (`bench scale`).
pub const SEARCH_CHUNK: usize = 65536;

/// Whether `count` items are worth splitting into chunks of `chunk` on the pool: more than
/// one thread, and at least two chunks.
pub fn worth_splitting(count: usize, chunk: usize) -> bool {
    #[cfg(feature = "parallel")]
    return count >= 2 * chunk && rayon::current_num_threads() > 1;
    #[cfg(not(feature = "parallel"))]
    {
        let _ = (count, chunk);
        false
    }
}

/// Runs `f` on a thread of the current rayon pool (this one, if it is one of them) while
/// every other thread of the pool keeps looking for its chunks ([`help_until`]), when the pool
/// has more than one thread; otherwise here. The loops of `f` then hand their chunks to
/// threads that are awake: a thread that fell asleep between two loops took longer to wake on
/// this machine than the loop took, so that two threads ran slower than one (`crumble run
/// pile` on two threads spent a quarter of its time in the kernel). Inside `f`, a nested call
/// just runs its work: the helpers are already there.
pub fn on_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    #[cfg(feature = "parallel")]
    if rayon::current_num_threads() > 1 && !HELPED.get() {
        let done = &std::sync::atomic::AtomicBool::new(false);
        return rayon::scope(|scope| {
            for _ in 1..rayon::current_num_threads() {
                scope.spawn(move |_| help_until(done));
            }
            HELPED.set(true);
            // Ends the help when `f` returns or unwinds (a helper left waiting would keep the
            // scope from ever ending).
            let _end = EndOfHelp(done);
            f()
        });
    }
    f()
}

/// Looks without finding work between two of a helper's offers of its core to the system.
#[cfg(feature = "parallel")]
const IDLE_LOOKS_PER_OS_YIELD: u32 = 16;

/// Dropped when the work that [`on_pool`] runs ends: tells its helpers to stop.
#[cfg(feature = "parallel")]
struct EndOfHelp<'a>(&'a std::sync::atomic::AtomicBool);

#[cfg(feature = "parallel")]
impl Drop for EndOfHelp<'_> {
    fn drop(&mut self) {
        HELPED.set(false);
        self.0.store(true, std::sync::atomic::Ordering::Release);
    }
}

#[cfg(feature = "parallel")]
thread_local! {
    /// Whether this thread is running work of [`on_pool`] that the pool's other threads help.
    static HELPED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Takes the pool's pending work, and waits for more without sleeping, until `done`. The
/// thread that runs the helped work never starts a helper of its own while that work runs:
/// its helpers are the oldest jobs in its queue, and rayon's other threads steal the oldest
/// first, while the thread itself takes its newest first (a helper it started would wait here
/// for its own end). Work from elsewhere that this thread takes meanwhile is only
/// work it would have done anyway; it returns when that work does. Every
/// [`IDLE_LOOKS_PER_OS_YIELD`] looks that find nothing it offers its core to the system: without
/// that, two runs side by side on a two-core machine, two threads each, took 1.8× as long as
/// on one thread each, their helpers spinning on the cores the other run needed.
#[cfg(feature = "parallel")]
fn help_until(done: &std::sync::atomic::AtomicBool) {
    let mut idle_looks: u32 = 0;
    while !done.load(std::sync::atomic::Ordering::Acquire) {
        if rayon::yield_now() == Some(rayon::Yield::Executed) {
            idle_looks = 0;
            continue;
        }
        idle_looks = idle_looks.wrapping_add(1);
        if idle_looks.is_multiple_of(IDLE_LOOKS_PER_OS_YIELD) {
            // Now and then the core goes to whatever else the machine has to run (another
            // process's step, when more threads run than there are cores).
            std::thread::yield_now();
        } else {
            // A short pause between looks, so as not to hammer the queues it reads.
            for _ in 0..32 {
                std::hint::spin_loop();
            }
        }
    }
}

/// The first `f(item)` that is `Some`, in the order of `items`, looked for on all threads of
/// the current rayon pool in chunks of [`SEARCH_CHUNK`] when [`worth_splitting`]: the same item
/// whatever the thread count.
pub fn first_in_order<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&T) -> Option<R> + Sync + Send,
) -> Option<R> {
    first_index_in_order(items.len(), |k| f(&items[k]))
}

/// The first `f(k)` for k in `0..count` that is `Some`, as [`first_in_order`] looks for it.
pub fn first_index_in_order<R: Send>(
    count: usize,
    f: impl Fn(usize) -> Option<R> + Sync + Send,
) -> Option<R> {
    #[cfg(feature = "parallel")]
    if worth_splitting(count, SEARCH_CHUNK) {
        use rayon::prelude::*;
        return (0..count)
            .into_par_iter()
            .with_min_len(SEARCH_CHUNK)
            .find_map_first(f);
    }
    (0..count).find_map(f)
}

/// `f(k, a_k, b_k)` for every k of two slices of equal length, on all threads of the current
/// rayon pool in chunks of `chunk` when [`worth_splitting`]. Each call writes only its own
/// items, so the result is the same whatever the thread count.
pub fn for_each_zipped<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    chunk: usize,
    f: impl Fn(usize, &mut A, &mut B) + Sync + Send,
) {
    #[cfg(feature = "parallel")]
    if worth_splitting(a.len(), chunk) {
        use rayon::prelude::*;
        a.par_iter_mut()
            .zip(b.par_iter_mut())
            .enumerate()
            .with_min_len(chunk)
            .for_each(|(k, (a, b))| f(k, a, b));
        return;
    }
    #[cfg(not(feature = "parallel"))]
    let _ = chunk;
    a.iter_mut()
        .zip(b.iter_mut())
        .enumerate()
        .for_each(|(k, (a, b))| f(k, a, b));
}

/// `f(k, item_k)` for every item, on all threads of the current rayon pool in chunks of
/// `chunk` when [`worth_splitting`]. Each call writes only its own item, so the result is the
/// same whatever the thread count.
pub fn for_each_indexed<A: Send>(
    items: &mut [A],
    chunk: usize,
    f: impl Fn(usize, &mut A) + Sync + Send,
) {
    #[cfg(feature = "parallel")]
    if worth_splitting(items.len(), chunk) {
        use rayon::prelude::*;
        items
            .par_iter_mut()
            .enumerate()
            .with_min_len(chunk)
            .for_each(|(k, item)| f(k, item));
        return;
    }
    #[cfg(not(feature = "parallel"))]
    let _ = chunk;
    items
        .iter_mut()
        .enumerate()
        .for_each(|(k, item)| f(k, item));
}

/// Memory kept from one call of [`map_zipped_in_order_into`] to the next: on more than one
/// thread each chunk of items writes its results into its own span of `spans` (as long as the
/// chunk), and the spans are then copied, in order, to the output on all threads. Kept, it
/// spares every call the allocation of a vector per chunk and their growth.
#[derive(Clone, Debug, Default)]
pub struct ChunkSpans<R> {
    #[cfg(feature = "parallel")]
    spans: Vec<R>,
    #[cfg(feature = "parallel")]
    counts: Vec<usize>,
    /// On one thread only, nothing is kept.
    #[cfg(not(feature = "parallel"))]
    unused: std::marker::PhantomData<R>,
}

/// `items.filter_map(f)` keeping the input order, written into `out` (cleared first; its
/// memory is reused), where `f` is given the item's index and also reads and writes the item's
/// own entry of `states` (what the loop keeps per item from one step to the next; `()` for a
/// loop that keeps nothing), on all threads of the current rayon
/// pool in chunks of `chunk` items when [`worth_splitting`]; each thread gets working memory
/// from `init`. The order, and so every sum taken over the result, is the same whatever the
/// thread count. `R::default()` only fills memory that is overwritten before it is read.
pub fn map_zipped_in_order_into<T: Sync, U: Send, S, R: Copy + Default + Send + Sync>(
    items: &[T],
    states: &mut [U],
    chunk: usize,
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, usize, &T, &mut U) -> Option<R> + Sync + Send,
    spans: &mut ChunkSpans<R>,
    out: &mut Vec<R>,
) {
    debug_assert_eq!(items.len(), states.len(), "one state per item");
    #[cfg(feature = "parallel")]
    if worth_splitting(items.len(), chunk) {
        use rayon::prelude::*;
        let ChunkSpans { spans, counts } = spans;
        if spans.len() < items.len() {
            spans.resize(items.len(), R::default());
        }
        spans[..items.len()]
            .par_chunks_mut(chunk)
            .zip(items.par_chunks(chunk))
            .zip(states.par_chunks_mut(chunk))
            .enumerate()
            .map_init(init, |scratch, (c, ((span, items), states))| {
                let mut count = 0;
                for (k, (item, state)) in (c * chunk..).zip(items.iter().zip(states)) {
                    if let Some(result) = f(scratch, k, item, state) {
                        span[count] = result;
                        count += 1;
                    }
                }
                count
            })
            .collect_into_vec(counts);
        // Only what the output grows by is filled before it is overwritten.
        out.resize(counts.iter().sum(), R::default());
        let mut rest = &mut out[..];
        let mut copies = Vec::with_capacity(counts.len());
        for (span, &count) in spans.chunks(chunk).zip(counts.iter()) {
            let (head, tail) = rest.split_at_mut(count);
            copies.push((head, &span[..count]));
            rest = tail;
        }
        copies
            .into_par_iter()
            .with_min_len(COPY_SPANS)
            .for_each(|(to, from)| to.copy_from_slice(from));
        return;
    }
    #[cfg(not(feature = "parallel"))]
    let _ = (chunk, spans);
    let mut scratch = init();
    out.clear();
    // A plain loop, each result pushed as it comes: the `extend` of a `filter_map` it
    // replaced was slower (the narrow phase goes through here on one thread).
    for (k, (item, state)) in items.iter().zip(states.iter_mut()).enumerate() {
        if let Some(result) = f(&mut scratch, k, item, state) {
            out.push(result);
        }
    }
}

/// Spans per job of [`map_zipped_in_order_into`]'s copy: a span is a few hundred results at
/// most, copied in microseconds, less than handing it to another thread costs.
#[cfg(feature = "parallel")]
const COPY_SPANS: usize = 16;

/// `f(k, out)` for every k in `0..count`, each call pushing k's results (any number) onto
/// `out`: all of them, in the order of k, whatever the thread count. On all threads of the
/// current rayon pool in chunks of `chunk` when [`worth_splitting`] (each job pushing onto a
/// vector of its own, joined in order at the end); otherwise onto one vector, with no memory
/// but its own.
pub fn flat_map_indices_in_order<R: Send>(
    count: usize,
    chunk: usize,
    f: impl Fn(usize, &mut Vec<R>) + Sync + Send,
) -> Vec<R> {
    #[cfg(feature = "parallel")]
    if worth_splitting(count, chunk) {
        use rayon::prelude::*;
        let parts: Vec<Vec<R>> = (0..count)
            .into_par_iter()
            .with_min_len(chunk)
            .fold(Vec::new, |mut out, k| {
                f(k, &mut out);
                out
            })
            .collect();
        return parts.into_iter().flatten().collect();
    }
    #[cfg(not(feature = "parallel"))]
    let _ = chunk;
    let mut out = Vec::new();
    for k in 0..count {
        f(k, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Work run on the pool by two outside threads at once (two worlds stepping side by side,
    /// each with helpers looking for its chunks) finishes, and each gets the serial result:
    /// a helper that takes the other's work returns when that work does.
    #[test]
    fn two_runs_on_the_pool_at_once_both_finish_with_the_serial_result() {
        let count = 5 * PAIR_CHUNK + 3;
        let serial: Vec<usize> = (0..count).map(|k| k * 3 + 1).collect();
        std::thread::scope(|scope| {
            let runs: Vec<_> = (0..2)
                .map(|_| {
                    scope.spawn(|| {
                        (0..200).all(|_| {
                            on_pool(|| {
                                flat_map_indices_in_order(count, PAIR_CHUNK, |k, out| {
                                    out.push(k * 3 + 1);
                                })
                            }) == serial
                        })
                    })
                })
                .collect();
            for run in runs {
                assert!(run.join().unwrap(), "a run on the pool gave another result");
            }
        });
    }

    /// The ordered map gives the serial result on any pool, whether it splits or not, also
    /// when whole chunks give nothing (a long run of items is dropped).
    #[test]
    fn ordered_maps_give_the_serial_result_split_or_not() {
        let kept = |k: usize| !k.is_multiple_of(3) && !(PAIR_CHUNK..4 * PAIR_CHUNK).contains(&k);
        for count in [3, 2 * PAIR_CHUNK - 1, 5 * PAIR_CHUNK + 7] {
            // Each kept item gives two results, the others none.
            let serial: Vec<usize> = (0..count)
                .filter(|&k| kept(k))
                .flat_map(|k| [k * k, k])
                .collect();
            let mapped = on_pool(|| {
                flat_map_indices_in_order(count, PAIR_CHUNK, |k, out| {
                    if kept(k) {
                        out.extend([k * k, k]);
                    }
                })
            });
            assert_eq!(mapped, serial, "{count} items");
            let items: Vec<usize> = (0..count).collect();
            let first = first_in_order(&items, |&k| (k > count / 2 && k % 7 == 0).then_some(k));
            assert_eq!(
                first,
                items.iter().copied().find(|&k| k > count / 2 && k % 7 == 0)
            );
        }
    }

    /// The ordered map into kept memory gives the serial result, and each item's state as the
    /// serial loop leaves it, call after call with the same memory: after a longer output
    /// (whose stale tail must go), after a shorter one (the output grows), and from items
    /// whose results fill whole spans or leave them empty.
    #[test]
    fn the_ordered_map_into_kept_memory_gives_the_serial_result_call_after_call() {
        let kept = |k: usize, round: usize| {
            !(k + round).is_multiple_of(3) && !(PAIR_CHUNK..(2 + round) * PAIR_CHUNK).contains(&k)
        };
        let mut spans = ChunkSpans::default();
        let mut out = vec![usize::MAX; 9 * PAIR_CHUNK];
        for (round, count) in [5 * PAIR_CHUNK + 7, 3, 7 * PAIR_CHUNK, 2 * PAIR_CHUNK + 1]
            .into_iter()
            .enumerate()
        {
            let items: Vec<usize> = (0..count).collect();
            let serial: Vec<usize> = items
                .iter()
                .filter(|&&k| kept(k, round))
                .map(|k| k * k + round)
                .collect();
            let mut states = vec![0usize; count];
            on_pool(|| {
                map_zipped_in_order_into(
                    &items,
                    &mut states,
                    PAIR_CHUNK,
                    || (),
                    |_, index, &k, state| {
                        assert_eq!(index, k, "the item's index");
                        *state = k + 1;
                        kept(k, round).then_some(k * k + round)
                    },
                    &mut spans,
                    &mut out,
                )
            });
            assert_eq!(out, serial, "round {round}, {count} items");
            assert!(states.iter().enumerate().all(|(k, &s)| s == k + 1));
        }
    }
}
