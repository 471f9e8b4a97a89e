//! Long series reduced before they are drawn: a line to the minimum and maximum of each of
//! ~1000 bins of x (in x order within the bin, so a spike survives), a band to the lowest low
//! and highest high of each bin, markers and steps to every k-th point.

/// Most points of a series drawn (beyond: min/max per bin).
pub const MAX_POINTS: usize = 2000;

/// The bin of `x` among `bins` over `[x0, x1]`.
fn bin_of(x: f64, x0: f64, x1: f64, bins: usize) -> usize {
    (((x - x0) / (x1 - x0) * bins as f64) as usize).min(bins - 1)
}

fn x_range<T>(pts: &[T], x: impl Fn(&T) -> f64) -> (f64, f64) {
    pts.iter()
        .map(&x)
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// A line reduced to the min and max of each bin (in x order within the bin); NaN gaps kept.
pub(super) fn reduce(pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let bins = MAX_POINTS / 2;
    let (x0, x1) = x_range(&pts, |p| p.0);
    if x1 <= x0 {
        return thin(pts);
    }
    let mut out = Vec::with_capacity(MAX_POINTS + 16);
    // The open bin: its index, its lowest and highest point, and whether a gap fell in it.
    type Bin = (usize, (f64, f64), (f64, f64), bool);
    let mut cur: Option<Bin> = None;
    let flush = |out: &mut Vec<(f64, f64)>, c: Option<Bin>| {
        if let Some((_, lo, hi, gap)) = c {
            let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            out.push(a);
            if b != a {
                out.push(b);
            }
            if gap {
                out.push((b.0, f64::NAN));
            }
        }
    };
    for p in pts {
        if !p.0.is_finite() {
            continue;
        }
        let b = bin_of(p.0, x0, x1, bins);
        if cur.is_some_and(|c| c.0 != b) {
            flush(&mut out, cur.take());
        }
        if !p.1.is_finite() {
            match cur.as_mut() {
                Some(c) => c.3 = true,
                // A gap that opens a bin breaks the line before the bin's points.
                None => out.push((p.0, f64::NAN)),
            }
            continue;
        }
        match cur.as_mut() {
            None => cur = Some((b, p, p, false)),
            Some(c) => {
                if p.1 < c.1.1 {
                    c.1 = p;
                }
                if p.1 > c.2.1 {
                    c.2 = p;
                }
            }
        }
    }
    flush(&mut out, cur);
    out
}

/// A band reduced to the lowest low and highest high of each bin.
pub(super) fn reduce_band(pts: Vec<(f64, f64, f64)>) -> Vec<(f64, f64, f64)> {
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let bins = MAX_POINTS / 2;
    let (x0, x1) = x_range(&pts, |p| p.0);
    if x1 <= x0 {
        return thin(pts);
    }
    let mut out: Vec<(f64, f64, f64)> = Vec::with_capacity(bins);
    let mut last_bin = usize::MAX;
    for p in pts {
        let b = bin_of(p.0, x0, x1, bins);
        if b == last_bin
            && let Some(o) = out.last_mut()
        {
            o.1 = o.1.min(p.1);
            o.2 = o.2.max(p.2);
        } else {
            out.push(p);
            last_bin = b;
        }
    }
    out
}

/// Every k-th point, so at most [`MAX_POINTS`] are drawn (markers, steps).
pub(super) fn thin<T: Copy>(pts: Vec<T>) -> Vec<T> {
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let k = pts.len().div_ceil(MAX_POINTS);
    pts.into_iter().step_by(k).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_keeps_spikes_and_gaps() {
        let mut pts: Vec<(f64, f64)> = (0..100_000).map(|i| (i as f64, 0.0)).collect();
        pts[54_321].1 = 7.0;
        pts[70_000].1 = f64::NAN;
        let r = reduce(pts);
        assert!(r.len() <= MAX_POINTS + 16, "{}", r.len());
        assert!(r.iter().any(|p| p.1 == 7.0));
        assert!(r.iter().any(|p| p.1.is_nan()));
    }
}
