//! The hot kernels compiled twice, for the baseline instruction set and for the wider
//! vectors of newer processors (x86-64-v3: AVX2, 256 bits), and the choice between them
//! made at run time (`pulp`, which faer uses for the same purpose): the binary runs on any
//! x86-64 processor and uses the wider vectors where the processor has them.
//!
//! Both versions give the same bits. Rust never contracts a multiply and an add into a
//! fused multiply-add, nor reorders floating-point sums, so a kernel compiled for AVX2
//! does the same IEEE operations on each element, in the same order, as the baseline one,
//! only more of them at once. The test `the_wide_kernels_give_the_baseline_bits` checks
//! it on the kernels that use [`wide_kernel!`](crate::wide_kernel).
//!
//! To make a kernel wide, write it as a free function inside [`wide_kernel!`](crate::wide_kernel); what it
//! calls must be `#[inline(always)]` to be compiled with the wider instructions too.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

static WIDE: AtomicBool = AtomicBool::new(true);

/// Whether the kernels may use the processor's wider vectors (the default; `pulp`
/// then picks the widest instruction set the processor has, at run time).
#[inline]
pub fn wide() -> bool {
    WIDE.load(Ordering::Relaxed)
}

/// Let the kernels use the wider vectors (`on`) or only the baseline instructions (the
/// test `the_wide_kernels_give_the_baseline_bits` compares the two; the results are the
/// same bits either way). Returns the setting before.
pub fn set_wide(on: bool) -> bool {
    WIDE.swap(on, Ordering::Relaxed)
}

/// The instruction set the kernels' wide version runs on: x86-64-v3 where the processor
/// has it, else the baseline; detected once.
#[inline]
pub fn arch() -> pulp::Arch {
    static ARCH: OnceLock<pulp::Arch> = OnceLock::new();
    *ARCH.get_or_init(pulp::Arch::new)
}

/// A function compiled for the baseline and for the processor's wider vectors (through
/// `pulp`'s dispatch on [`arch`]), the version chosen by [`wide`] at each call.
/// The body is an ordinary function body.
#[macro_export]
macro_rules! wide_kernel {
    ($(#[$meta:meta])* $vis:vis fn $name:ident ($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            struct Op<F>(F);
            impl<R, F: FnMut() -> R> pulp::WithSimd for Op<F> {
                type Output = R;
                #[inline(always)]
                fn with_simd<S: pulp::Simd>(self, _simd: S) -> R {
                    let Op(mut f) = self;
                    f()
                }
            }
            let op = Op(
                #[inline(always)]
                || body($($arg),*),
            );
            if $crate::simd::wide() {
                $crate::simd::arch().dispatch(op)
            } else {
                let Op(mut f) = op;
                f()
            }
        }
    };
}
