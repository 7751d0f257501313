//! The seafloor: a flat bottom, a plane over an extent, or a grid of depths; the
//! planner's [`Seafloor`] (Eq. 3, `z_max(x, y)`) and the recording's geometry.

use seaband_planner::{HeightGrid, Seafloor};

use crate::scenario::SeafloorSection;
use crate::telemetry::SeafloorGeometry;

/// The seafloor of `[environment] seafloor`: the planner's model (flat, or a heightfield
/// grid) and the recording's geometry.
pub(super) fn seafloor(
    s: &SeafloorSection,
) -> Result<(Seafloor, Option<SeafloorGeometry>), String> {
    if let (Some(d), None, None) = (s.depth_m, &s.depths_m, s.slope) {
        return Ok((
            Seafloor::Flat { depth: d },
            Some(SeafloorGeometry::Flat { depth: d }),
        ));
    }
    // Grid rows along x, columns along y.
    let (origin, cell, rows): ([f64; 2], [f64; 2], Vec<Vec<f64>>) = match (
        s.depth_m,
        &s.depths_m,
        s.slope,
        s.origin,
        s.extent,
        s.cell_m,
    ) {
        (Some(d0), None, Some(slope), Some(o), Some(e), _) => {
            // A plane is exactly a bilinear 2 × 2 grid over the extent.
            let depth = |x: f64, y: f64| d0 + slope[0] * (x - o[0]) + slope[1] * (y - o[1]);
            let (x0, x1, y0, y1) = (e[0], e[1], e[2], e[3]);
            if !(x1 > x0 && y1 > y0) {
                return Err("extent must be [x_min, x_max, y_min, y_max] with max > min".into());
            }
            (
                [x0, y0],
                [x1 - x0, y1 - y0],
                vec![
                    vec![depth(x0, y0), depth(x0, y1)],
                    vec![depth(x1, y0), depth(x1, y1)],
                ],
            )
        }
        (None, Some(rows), None, Some(o), _, Some(c)) => (o, c, rows.clone()),
        _ => return Err("incomplete seafloor".into()),
    };
    let nrows = rows.len();
    let ncols = rows.first().map_or(0, Vec::len);
    if rows.iter().flatten().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err("seafloor depths must be positive (m below the surface)".into());
    }
    // Planner grid: depths[j * nx + i] with i along x.
    let mut depths = vec![0.0; nrows * ncols];
    for (i, row) in rows.iter().enumerate() {
        for (j, d) in row.iter().enumerate() {
            depths[j * nrows + i] = *d;
        }
    }
    let grid = HeightGrid::new(
        (origin[0], origin[1]),
        (cell[0], cell[1]),
        nrows,
        ncols,
        depths,
    )
    .map_err(|e| e.to_string())?;
    Ok((
        Seafloor::Heightfield(grid),
        Some(SeafloorGeometry::Grid {
            origin,
            cell,
            nrows,
            ncols,
            depths: rows.into_iter().flatten().collect(),
        }),
    ))
}
