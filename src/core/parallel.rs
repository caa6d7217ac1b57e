//! A small work-sharing pool over indices (scoped threads, no dependencies).

use std::sync::atomic::{AtomicUsize, Ordering};

/// Computes `job(i)` for i in 0..n on `threads` threads (0: as many as the machine
/// has), calling `progress(done, n)` after each; the results are in index order, so a
/// deterministic `job` gives the same vector whatever the thread count.
pub fn map<T: Send>(
    n: usize,
    threads: usize,
    job: &(dyn Fn(usize) -> T + Sync),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<T> {
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    }
    .clamp(1, n.max(1));
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let mut slots: Vec<Option<T>> = (0..n).map(|_| None).collect();
    let parts: Vec<Vec<(usize, T)>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= n {
                            break;
                        }
                        mine.push((i, job(i)));
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1, n);
                    }
                    mine
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a worker thread of parallel::map panicked"))
            .collect()
    });
    for (i, v) in parts.into_iter().flatten() {
        slots[i] = Some(v);
    }
    slots
        .into_iter()
        .map(|v| v.expect("every index is computed"))
        .collect()
}

#[cfg(test)]
mod tests {

    use crate::core::parallel::map;
    #[test]
    fn parallel_map_keeps_order_whatever_the_threads() {
        let f = |i: usize| (i as f64).sqrt().sin();
        let one = map(97, 1, &f, &|_, _| {});
        for t in [2, 3, 8, 200] {
            let many = map(97, t, &f, &|_, _| {});
            assert_eq!(
                one.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                many.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
        assert!(map(0, 4, &f, &|_, _| {}).is_empty());
    }
}
