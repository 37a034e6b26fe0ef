//! An in-process memo of solved designs: each distinct design input is solved once per process,
//! however many runs of a sweep ask for it and on however many threads.
//!
//! The key is the content hash of everything the solver sees ([`Key`], bit for bit), so a memo
//! hit returns exactly what a fresh solve would. The first caller of a key solves while the
//! others asking for the same key wait for its answer; callers of other keys are not held up.

use std::any::Any;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use crate::cache::Key;

type Slot = Arc<OnceLock<Box<dyn Any + Send + Sync>>>;

static MEMO: Mutex<Option<HashMap<[u8; 32], Slot>>> = Mutex::new(None);

/// The answer for `key`: the memoised one, or `solve()`'s, kept for the next caller. `kind`
/// names the problem (part of the key, so that two kinds of problem with equal numbers differ).
pub fn solve_once<T: Clone + Send + Sync + 'static>(
    kind: &str,
    mut key: Key,
    solve: impl FnOnce() -> T,
) -> T {
    key.text(kind);
    let digest = key.digest();
    let slot: Slot = {
        let mut memo = MEMO.lock().unwrap_or_else(|e| e.into_inner());
        memo.get_or_insert_with(HashMap::new)
            .entry(digest)
            .or_default()
            .clone()
    };
    let answer = slot.get_or_init(|| Box::new(solve()));
    match answer.downcast_ref::<T>() {
        Some(t) => t.clone(),
        // Unreachable while `kind` is part of the key: a kind always answers with one type.
        None => panic!("design memo: `{kind}` answered with another type"),
    }
}

/// Distinct design inputs solved so far in this process.
pub fn len() -> usize {
    MEMO.lock()
        .unwrap_or_else(|e| e.into_inner())
        .as_ref()
        .map_or(0, HashMap::len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn a_key_is_solved_once_across_threads() {
        static SOLVES: AtomicUsize = AtomicUsize::new(0);
        let answers: Vec<f64> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..4)
                .map(|_| {
                    s.spawn(|| {
                        let mut key = Key::default();
                        key.floats(&[1.5, -2.0]);
                        solve_once("memo test", key, || {
                            SOLVES.fetch_add(1, Ordering::SeqCst);
                            std::thread::sleep(std::time::Duration::from_millis(20));
                            42.0_f64
                        })
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(answers, vec![42.0; 4]);
        assert_eq!(SOLVES.load(Ordering::SeqCst), 1);
        let mut other = Key::default();
        other.floats(&[1.5, -2.0]);
        assert_eq!(solve_once("memo test, other kind", other, || 7_u32), 7);
    }
}
