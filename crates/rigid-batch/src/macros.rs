//! The two macros of the kernel plumbing: `rows!` (row access to a pair of SoA views) and
//! `body!` (the [`crate::exec::Body`] of an element-wise kernel from one lane expression).
//! Together with [`crate::exec::map`] they are the whole shell of an element-wise kernel.

/// Implements [`crate::exec::RowsRef`] / [`crate::exec::RowsMut`] and [`crate::exec::Member`]
/// for a pair of SoA views with the given components (`Real` of the invoking width).
///
/// `rows!(PosesRef, PosesMut, 7, [tx, ty, tz, qw, qx, qy, qz]);`
macro_rules! rows {
    ($Ref:ident, $Mut:ident, $k:literal, [$first:ident $(, $f:ident)*]) => {
        impl $crate::exec::RowsRef for $Ref<'_> {
            type Row = [Real; $k];
            #[inline(always)]
            fn cut(self, n: usize) -> Self {
                $Ref { $first: &self.$first[..n] $(, $f: &self.$f[..n])* }
            }
            #[inline(always)]
            fn get(&self, i: usize) -> [Real; $k] {
                [self.$first[i] $(, self.$f[i])*]
            }
        }
        impl $crate::exec::RowsMut for $Mut<'_> {
            type Row = [Real; $k];
            #[inline(always)]
            fn n(&self) -> usize {
                self.$first.len()
            }
            #[inline(always)]
            fn cut(self, n: usize) -> Self {
                $Mut { $first: &mut self.$first[..n] $(, $f: &mut self.$f[..n])* }
            }
            #[inline(always)]
            fn get(&self, i: usize) -> [Real; $k] {
                [self.$first[i] $(, self.$f[i])*]
            }
            #[inline(always)]
            fn set(&mut self, i: usize, r: [Real; $k]) {
                let [$first $(, $f)*] = r;
                self.$first[i] = $first;
                $(self.$f[i] = $f;)*
            }
        }
        impl $crate::exec::Member for $Ref<'_> {
            #[inline]
            fn member_len(&self) -> usize {
                self.$first.len()
            }
            #[inline]
            fn head(&self) -> usize {
                $crate::exec::head_len(self.$first.as_ptr(), self.$first.len())
            }
        }
        impl $crate::exec::Member for $Mut<'_> {
            #[inline]
            fn member_len(&self) -> usize {
                self.$first.len()
            }
            #[inline]
            fn head(&self) -> usize {
                $crate::exec::head_len(self.$first.as_ptr(), self.$first.len())
            }
        }
    };
}
pub(crate) use rows;

/// Defines an element-wise kernel body: a `Copy` struct of broadcast parameters implementing
/// [`crate::exec::Body`] for `(inputs…, output)`, whose loop loads row `i` of every input,
/// evaluates one lane expression and stores row `i` of the output.
///
/// `body!(Name { p: T, … } : (a: ARef, b: BRef) => o: OutMut, <M> |s| expr);` — inside `expr`,
/// `a`, `b` are the rows of element `i`, `s` is the struct, `M` the multiply-add.
/// `body!(Name … : (b: BRef) => inplace o: OMut, <M> |s| expr);` is the in-place form: the body
/// takes `(o, inputs…)` (the in-out view first) and `o` is also the row of element `i`.
///
/// `… <M> |s| as_is(check) => fast, else full);` is the checked form of either: the rows go in
/// blocks of [`crate::exec::AS_IS_BLOCK`]; a block whose every row passes `check` (a `bool` of
/// the rows, e.g. "every quaternion is unit to rounding") is written by `fast`, any other block
/// by `full` (out of place: `fast` and `check` in one pass, the block written again by `full`
/// when a row fails; in place, where the inputs are overwritten: `check` first).
/// `fast` must give the same bits as `full` on the rows `check` passes (it skips work that
/// leaves such rows unchanged), so the result never depends on how rows fall into blocks.
macro_rules! body {
    ($Body:ident $({ $($p:ident : $pt:ty),* $(,)? })? : ($($v:ident : $V:ident),*) => $o:ident : $O:ident, <$m:ident> |$s:ident| as_is($c:expr) => $e:expr, else $full:expr) => {
        #[derive(Clone, Copy)]
        struct $Body { $($($p: $pt),*)? }
        impl<'a> $crate::exec::Body<($($V<'a>,)* $O<'a>,)> for $Body {
            const OUT: usize = [$(stringify!($v)),*].len();
            #[inline(always)]
            #[allow(unused_variables)]
            fn run<$m: $crate::simd::Madd>(self, ($($v,)* $o,): ($($V<'a>,)* $O<'a>,)) {
                let $s = self;
                let n = $crate::exec::RowsMut::n(&$o);
                $(let $v = $crate::exec::RowsRef::cut($v, n);)*
                let mut out = $crate::exec::RowsMut::cut($o, n);
                let mut start = 0;
                while start < n {
                    let end = (start + $crate::exec::AS_IS_BLOCK).min(n);
                    // The fast lane and the test in one pass over the block (the inputs are
                    // loaded once); a block with a row that fails the test is written again.
                    let mut as_is = true;
                    for i in start..end {
                        $(let $v = $crate::exec::RowsRef::get(&$v, i);)*
                        as_is &= $c;
                        $crate::exec::RowsMut::set(&mut out, i, $e);
                    }
                    if !as_is {
                        for i in start..end {
                            $(let $v = $crate::exec::RowsRef::get(&$v, i);)*
                            $crate::exec::RowsMut::set(&mut out, i, $full);
                        }
                    }
                    start = end;
                }
            }
        }
    };
    ($Body:ident $({ $($p:ident : $pt:ty),* $(,)? })? : ($($v:ident : $V:ident),*) => inplace $o:ident : $O:ident, <$m:ident> |$s:ident| as_is($c:expr) => $e:expr, else $full:expr) => {
        #[derive(Clone, Copy)]
        struct $Body { $($($p: $pt),*)? }
        impl<'a> $crate::exec::Body<($O<'a>, $($V<'a>,)*)> for $Body {
            const OUT: usize = 0;
            #[inline(always)]
            #[allow(unused_variables)]
            fn run<$m: $crate::simd::Madd>(self, ($o, $($v,)*): ($O<'a>, $($V<'a>,)*)) {
                let $s = self;
                let n = $crate::exec::RowsMut::n(&$o);
                $(let $v = $crate::exec::RowsRef::cut($v, n);)*
                let mut out = $crate::exec::RowsMut::cut($o, n);
                let mut start = 0;
                while start < n {
                    let end = (start + $crate::exec::AS_IS_BLOCK).min(n);
                    let mut as_is = true;
                    for i in start..end {
                        $(let $v = $crate::exec::RowsRef::get(&$v, i);)*
                        let $o = $crate::exec::RowsMut::get(&out, i);
                        as_is &= $c;
                    }
                    if as_is {
                        for i in start..end {
                            $(let $v = $crate::exec::RowsRef::get(&$v, i);)*
                            let $o = $crate::exec::RowsMut::get(&out, i);
                            $crate::exec::RowsMut::set(&mut out, i, $e);
                        }
                    } else {
                        for i in start..end {
                            $(let $v = $crate::exec::RowsRef::get(&$v, i);)*
                            let $o = $crate::exec::RowsMut::get(&out, i);
                            $crate::exec::RowsMut::set(&mut out, i, $full);
                        }
                    }
                    start = end;
                }
            }
        }
    };
    ($Body:ident $({ $($p:ident : $pt:ty),* $(,)? })? : ($($v:ident : $V:ident),*) => $o:ident : $O:ident, <$m:ident> |$s:ident| $e:expr) => {
        #[derive(Clone, Copy)]
        struct $Body { $($($p: $pt),*)? }
        impl<'a> $crate::exec::Body<($($V<'a>,)* $O<'a>,)> for $Body {
            const OUT: usize = [$(stringify!($v)),*].len();
            #[inline(always)]
            #[allow(unused_variables)]
            fn run<$m: $crate::simd::Madd>(self, ($($v,)* $o,): ($($V<'a>,)* $O<'a>,)) {
                let $s = self;
                let n = $crate::exec::RowsMut::n(&$o);
                $(let $v = $crate::exec::RowsRef::cut($v, n);)*
                let mut out = $crate::exec::RowsMut::cut($o, n);
                for i in 0..n {
                    $(let $v = $crate::exec::RowsRef::get(&$v, i);)*
                    $crate::exec::RowsMut::set(&mut out, i, $e);
                }
            }
        }
    };
    ($Body:ident $({ $($p:ident : $pt:ty),* $(,)? })? : ($($v:ident : $V:ident),*) => inplace $o:ident : $O:ident, <$m:ident> |$s:ident| $e:expr) => {
        #[derive(Clone, Copy)]
        struct $Body { $($($p: $pt),*)? }
        impl<'a> $crate::exec::Body<($O<'a>, $($V<'a>,)*)> for $Body {
            const OUT: usize = 0;
            #[inline(always)]
            #[allow(unused_variables)]
            fn run<$m: $crate::simd::Madd>(self, ($o, $($v,)*): ($O<'a>, $($V<'a>,)*)) {
                let $s = self;
                let n = $crate::exec::RowsMut::n(&$o);
                $(let $v = $crate::exec::RowsRef::cut($v, n);)*
                let mut out = $crate::exec::RowsMut::cut($o, n);
                for i in 0..n {
                    $(let $v = $crate::exec::RowsRef::get(&$v, i);)*
                    let $o = $crate::exec::RowsMut::get(&out, i);
                    $crate::exec::RowsMut::set(&mut out, i, $e);
                }
            }
        }
    };
}
pub(crate) use body;
