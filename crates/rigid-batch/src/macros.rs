//! `lanewise!`: stamps the [`crate::exec::Body`] of an element-wise kernel from a lane function.

/// Defines a kernel body struct that applies a lane function `fn<M: Madd>(Real, …) -> [Real; K]`
/// to every element.
///
/// Out of place: `lanewise!(Name: InRef [field: binding, …] => OutMut [field: binding, …], lane);`
/// In place: `lanewise!(Name: inplace ViewMut [field: binding, …], lane);`
/// Bindings name the re-sliced component slices (they must be distinct). Broadcast parameters:
/// `lanewise!(Name { p: [Real; 12] }: …, lane)` passes `self.p` as the lane's first argument.
macro_rules! lanewise {
    ($Body:ident $({ $p:ident : $pt:ty })? : $In:ident [$($if:ident : $ib:ident),+] => $Out:ident [$($of:ident : $ob:ident),+], $lane:ident) => {
        #[derive(Clone, Copy)]
        struct $Body { $($p: $pt)? }
        impl<'a, 'b> $crate::exec::Body<($In<'a>, $Out<'b>)> for $Body {
            #[inline(always)]
            fn run<M: $crate::simd::Madd>(self, (src, dst): ($In<'a>, $Out<'b>)) {
                let n = src.len();
                $(let $ib = &src.$if[..n];)+
                $(let $ob = &mut dst.$of[..n];)+
                for i in 0..n {
                    [$($ob[i]),+] = $lane::<M>($(self.$p,)? $($ib[i]),+);
                }
            }
        }
    };
    ($Body:ident $({ $p:ident : $pt:ty })? : inplace $View:ident [$($f:ident : $b:ident),+], $lane:ident) => {
        #[derive(Clone, Copy)]
        struct $Body { $($p: $pt)? }
        impl<'a> $crate::exec::Body<($View<'a>,)> for $Body {
            #[inline(always)]
            fn run<M: $crate::simd::Madd>(self, (v,): ($View<'a>,)) {
                let n = v.len();
                $(let $b = &mut v.$f[..n];)+
                for i in 0..n {
                    [$($b[i]),+] = $lane::<M>($(self.$p,)? $($b[i]),+);
                }
            }
        }
    };
}
pub(crate) use lanewise;
