//! Large build arrays on transparent huge pages where the OS offers them.
//!
//! A BVH build writes tens of megabytes of fresh memory (references,
//! nodes, leaf blocks); with 4 KiB pages each page's first touch is a page
//! fault (about 2.5 us on a KVM guest: 40 ms for 64 MB), and every pass
//! over the references misses the TLB. On Linux the arrays are advised
//! `MADV_HUGEPAGE` before they are first written, so that the kernel backs
//! them with 2 MiB pages when it has them (as Embree does with its own
//! allocations); elsewhere, and when the advice is refused, the memory is
//! ordinary. The advice changes no byte of any array.

/// Arrays below this many bytes are not advised (they hold at most one
/// whole huge page).
const MIN_BYTES: usize = 4 << 20;

/// The size of a huge page on x86-64 and AArch64 Linux.
#[cfg(target_os = "linux")]
const HUGE_PAGE: usize = 2 << 20;

/// An empty vector with room for `n` items, its whole huge pages advised
/// for transparent huge pages (Linux) when it is large.
pub(crate) fn vec_with_capacity<T>(n: usize) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(n);
    if v.capacity() * size_of::<T>() >= MIN_BYTES {
        advise(v.as_ptr().cast(), v.capacity() * size_of::<T>());
    }
    v
}

/// Advises the whole huge pages of `[ptr, ptr + len)`, memory this process
/// owns and has not yet touched, for transparent huge pages.
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
fn advise(ptr: *const u8, len: usize) {
    let start = (ptr as usize).next_multiple_of(HUGE_PAGE);
    let end = (ptr as usize + len) & !(HUGE_PAGE - 1);
    if end > start {
        // SAFETY: the range lies inside an allocation of ours; the advice
        // only changes how the kernel backs its pages, never their
        // contents. A failure (no THP support) leaves ordinary pages.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise(_ptr: *const u8, _len: usize) {}
