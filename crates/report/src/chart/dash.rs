//! A dashed line cut in data coordinates: each dash keeps the vertices of
//! the line it runs along, and every point of it is placed once, so that
//! what is drawn lies on the line to the pixel rounding of one point.
//! (plotters' dashed path rounds the line's vertices to pixels first and
//! cuts the dashes between the rounded ones, rounding each cut again: at a
//! sharp bend of a crush contour a dash then missed the line by 1.7 px.)

/// The dashes, `on` pixels long with gaps of `off` pixels, along the line
/// through `pts` (data units), `per_px` the data units per pixel of each
/// axis.
pub(super) fn dashes(
    pts: &[(f64, f64)],
    per_px: (f64, f64),
    on: f64,
    off: f64,
) -> Vec<Vec<(f64, f64)>> {
    let (sx, sy) = per_px;
    let mut out = Vec::new();
    let mut dash: Vec<(f64, f64)> = pts.first().into_iter().copied().collect();
    let (mut solid, mut left) = (true, on);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0) / sx).hypot((b.1 - a.1) / sy);
        // Pixels of this segment already cut.
        let mut done = 0.0;
        while len - done > left {
            done += left;
            let f = done / len;
            let p = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            if solid {
                dash.push(p);
                out.push(std::mem::take(&mut dash));
                left = off;
            } else {
                dash.push(p);
                left = on;
            }
            solid = !solid;
        }
        left -= len - done;
        if solid {
            dash.push(b);
        }
    }
    if solid && dash.len() > 1 {
        out.push(dash);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::dashes;

    #[test]
    fn dashes_alternate_along_the_line_and_keep_its_bends() {
        // An L of 20 + 20 px at 1 data unit per px: dashes of 6, gaps of 4.
        let pts = [(0.0, 0.0), (20.0, 0.0), (20.0, 20.0)];
        let d = dashes(&pts, (1.0, 1.0), 6.0, 4.0);
        let starts: Vec<(f64, f64)> = d.iter().map(|d| d[0]).collect();
        assert_eq!(
            starts,
            vec![(0.0, 0.0), (10.0, 0.0), (20.0, 0.0), (20.0, 10.0)]
        );
        // The dash across the bend goes through the corner.
        assert_eq!(d[2], vec![(20.0, 0.0), (20.0, 6.0)]);
        assert_eq!(d[1], vec![(10.0, 0.0), (16.0, 0.0)]);
        // A gap across a bend, and a dash that turns with one.
        let d = dashes(&[(0.0, 0.0), (8.0, 0.0), (8.0, 8.0)], (1.0, 1.0), 6.0, 4.0);
        assert_eq!(
            d,
            vec![vec![(0.0, 0.0), (6.0, 0.0)], vec![(8.0, 2.0), (8.0, 8.0)]]
        );
        let d = dashes(
            &[(0.0, 0.0), (14.0, 0.0), (14.0, 10.0)],
            (1.0, 1.0),
            6.0,
            4.0,
        );
        assert_eq!(d[1], vec![(10.0, 0.0), (14.0, 0.0), (14.0, 2.0)]);
        // Every point lies on the line (here the L's two legs).
        let d = dashes(&pts, (0.5, 2.0), 6.0, 4.0);
        for p in d.iter().flatten() {
            assert!(p.1 == 0.0 || p.0 == 20.0, "{p:?} off the L");
        }
    }
}
