//! A memory budget shared by loading and rendering: every allocation whose
//! size comes from an input file is counted against it *before* it is made,
//! so that a small hostile file (a header promising 2^40 vertices, a JPEG
//! claiming 13000 x 13000 pixels, a triangle strip of 2^24 indices) is a
//! clear error instead of an abort or gigabytes of memory.
//!
//! The budget only grows: what is charged stays charged until the budget is
//! dropped (a loaded scene stays in memory while it is rendered, so its bytes
//! rightly count against the render's buffers). It is shared by reference
//! and thread-safe.
//!
//! ```
//! use lumen_math::budget::Budget;
//!
//! let budget = Budget::new(1000);
//! let v: Vec<u32> = budget.vec("indices", 100).unwrap(); // 400 bytes
//! assert!(v.capacity() >= 100 && v.is_empty());
//! let err = budget.charge("a decoded image", 700).unwrap_err();
//! assert_eq!(
//!     err.to_string(),
//!     "a decoded image needs 700 B but only 600 B of the 1000 B memory budget are left"
//! );
//! assert_eq!(budget.used(), 400);
//! ```

use std::sync::atomic::{AtomicU64, Ordering};

/// The largest default budget: 2 GiB.
pub const DEFAULT_MAX: u64 = 2 << 30;

/// A memory budget in bytes (see the module docs).
#[derive(Debug)]
pub struct Budget {
    limit: u64,
    used: AtomicU64,
}

/// An allocation the budget refused: what asked, for how much.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BudgetError {
    /// What asked for the memory (for example `"accessor 3 (2^24 VEC3 of f32)"`).
    pub what: String,
    /// The bytes it asked for (`u64::MAX` when the size overflowed).
    pub bytes: u64,
    /// The bytes already charged when it asked.
    pub used: u64,
    /// The budget.
    pub limit: u64,
}

impl std::fmt::Display for BudgetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let left = self.limit.saturating_sub(self.used);
        if self.bytes == u64::MAX {
            write!(
                f,
                "{} needs more memory than can be counted; the memory budget is {}",
                self.what,
                human(self.limit)
            )
        } else {
            write!(
                f,
                "{} needs {} but only {} of the {} memory budget are left",
                self.what,
                human(self.bytes),
                human(left),
                human(self.limit)
            )
        }
    }
}

impl std::error::Error for BudgetError {}

/// `bytes` in B, KiB, MiB or GiB (one decimal above 1 KiB).
#[must_use]
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if bytes < 1024 {
        return format!("{bytes} B");
    }
    let mut v = bytes as f64 / 1024.0;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    format!("{v:.1} {}", UNITS[u])
}

/// The default budget: `min(2 GiB, half of physical memory)`; 2 GiB when
/// physical memory cannot be read (`/proc/meminfo`'s `MemTotal` on Linux).
#[must_use]
pub fn default_limit() -> u64 {
    physical_memory().map_or(DEFAULT_MAX, |m| (m / 2).min(DEFAULT_MAX))
}

/// Total physical memory in bytes, from `/proc/meminfo` (Linux only).
#[must_use]
pub fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Parses a size such as `512M`, `2G`, `1.5GiB`, `100000` (bytes), `64k`,
/// for `--max-memory`. Units are powers of 1024.
///
/// # Errors
/// A message saying what is wrong with the text.
pub fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num
        .parse()
        .map_err(|_| format!("{s:?} is not a size such as 512M or 2G"))?;
    let mult: u64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        u => return Err(format!("unknown unit {u:?} in {s:?}: use K, M, G or T")),
    };
    let bytes = v * mult as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < 2f64.powi(63)) {
        return Err(format!("{s:?} is out of range"));
    }
    Ok(bytes as u64)
}

impl Default for Budget {
    /// A budget of [`default_limit`] bytes.
    fn default() -> Self {
        Self::new(default_limit())
    }
}

impl Budget {
    /// A budget of `limit` bytes, nothing used.
    #[must_use]
    pub const fn new(limit: u64) -> Self {
        Self {
            limit,
            used: AtomicU64::new(0),
        }
    }

    /// No limit (for tests and trusted input).
    #[must_use]
    pub const fn unlimited() -> Self {
        Self::new(u64::MAX)
    }

    /// The limit in bytes.
    #[must_use]
    pub fn limit(&self) -> u64 {
        self.limit
    }

    /// The bytes charged so far.
    #[must_use]
    pub fn used(&self) -> u64 {
        self.used.load(Ordering::Relaxed)
    }

    /// Counts `bytes` against the budget for `what`.
    ///
    /// # Errors
    /// [`BudgetError`] when they do not fit; nothing is charged then.
    pub fn charge(&self, what: impl Into<String>, bytes: u64) -> Result<(), BudgetError> {
        let mut used = self.used.load(Ordering::Relaxed);
        loop {
            let new = used.checked_add(bytes).filter(|&n| n <= self.limit);
            let Some(new) = new else {
                return Err(BudgetError {
                    what: what.into(),
                    bytes,
                    used,
                    limit: self.limit,
                });
            };
            match self
                .used
                .compare_exchange_weak(used, new, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => return Ok(()),
                Err(u) => used = u,
            }
        }
    }

    /// Counts `count` items of `size` bytes each (an overflowing product is
    /// refused).
    ///
    /// # Errors
    /// As [`Budget::charge`].
    pub fn charge_items(
        &self,
        what: impl Into<String>,
        count: u64,
        size: u64,
    ) -> Result<(), BudgetError> {
        self.charge(what, count.saturating_mul(size))
    }

    /// Counts `count` values of `T` against the budget.
    ///
    /// # Errors
    /// As [`Budget::charge`].
    pub fn charge_for<T>(&self, what: impl Into<String>, count: usize) -> Result<(), BudgetError> {
        self.charge_items(what, count as u64, std::mem::size_of::<T>() as u64)
    }

    /// Gives `bytes` back (for a buffer freed before the budget ends).
    pub fn release(&self, bytes: u64) {
        let _ = self
            .used
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |u| {
                Some(u.saturating_sub(bytes))
            });
    }

    /// An empty vector with room for `count` values of `T`, charged first and
    /// then reserved fallibly (`try_reserve_exact`): a failed reservation is
    /// a [`BudgetError`] too, never an abort.
    ///
    /// # Errors
    /// As [`Budget::charge`], or when the system refuses the memory.
    pub fn vec<T>(&self, what: impl Into<String>, count: usize) -> Result<Vec<T>, BudgetError> {
        let what = what.into();
        self.charge_for::<T>(what.clone(), count)?;
        let mut v = Vec::new();
        v.try_reserve_exact(count).map_err(|_| BudgetError {
            what: format!("{what} (the system refused the allocation)"),
            bytes: (count as u64).saturating_mul(std::mem::size_of::<T>() as u64),
            used: self.used(),
            limit: self.limit,
        })?;
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn charges_add_up_and_refusals_charge_nothing() {
        let b = Budget::new(100);
        b.charge("a", 60).unwrap();
        let e = b.charge("b", 41).unwrap_err();
        assert_eq!((e.bytes, e.used, e.limit), (41, 60, 100));
        assert_eq!(b.used(), 60);
        b.charge("c", 40).unwrap();
        assert!(b.charge("d", 1).is_err());
        b.release(50);
        assert_eq!(b.used(), 50);
    }

    #[test]
    fn overflowing_sizes_are_refused() {
        let b = Budget::new(u64::MAX - 1);
        let e = b
            .charge_items("2^40 vertices", 1 << 40, 1 << 30)
            .unwrap_err();
        assert!(e.to_string().contains("more memory than can be counted"));
        assert!(b.vec::<u64>("huge", usize::MAX).is_err());
        assert_eq!(b.used(), 0);
    }

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("2g"), Ok(2 << 30));
        assert_eq!(parse_size("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_size("100000"), Ok(100_000));
        assert!(parse_size("0").is_err());
        assert!(parse_size("12X").is_err());
        assert!(parse_size("").is_err());
        assert!(parse_size("1e30G").is_err());
    }

    #[test]
    fn the_default_is_at_most_2_gib() {
        let d = default_limit();
        assert!(d > 0 && d <= DEFAULT_MAX);
        assert_eq!(human(3 << 29), "1.5 GiB");
        assert_eq!(human(1023), "1023 B");
    }
}
