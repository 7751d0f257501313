//! The seafloor: a flat bottom, a plane over an extent, or a grid of depths; the
//! planner's [`Seafloor`] (Eq. 3, `z_max(x, y)`) and the recording's geometry.

use seaband_planner::{HeightGrid, Seafloor};

use crate::scenario::SeafloorSection;

/// The seafloor of `[environment] seafloor`: the planner's model (flat, or a heightfield
/// grid), which the physics and the recording use too.
pub(super) fn seafloor(s: &SeafloorSection) -> Result<Seafloor, String> {
    if let (Some(d), None, None) = (s.depth_m, &s.depths_m, s.slope) {
        return Ok(Seafloor::Flat { depth: d });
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
    // The planner's one grid validation (the world file's positive depths are checked
    // with the file, by `seaband_scenario`).
    let grid = HeightGrid::from_rows((origin[0], origin[1]), (cell[0], cell[1]), &rows)
        .map_err(|e| e.to_string())?;
    Ok(Seafloor::Heightfield(grid))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::telemetry::SeafloorGeometry;

    fn grid_section(depths: Vec<Vec<f64>>) -> SeafloorSection {
        SeafloorSection {
            depth_m: None,
            origin: Some([10.0, -4.0]),
            cell_m: Some([2.0, 5.0]),
            depths_m: Some(depths),
            slope: None,
            extent: None,
        }
    }

    /// One model for the planner and the recording: the file's rows run along x, and the
    /// recording's grid (rows along x) and the planner's `z_max` agree node for node.
    #[test]
    fn the_recording_sees_the_planners_grid_with_rows_along_x() {
        let rows = vec![vec![3.0, 4.0, 5.0], vec![6.0, 7.0, 8.0]];
        let floor = seafloor(&grid_section(rows.clone())).unwrap();
        let Some(SeafloorGeometry::Grid {
            origin,
            cell,
            nrows,
            ncols,
            depths,
        }) = SeafloorGeometry::of(&floor)
        else {
            panic!("a grid: {floor:?}");
        };
        assert_eq!(
            (origin, cell, nrows, ncols),
            ([10.0, -4.0], [2.0, 5.0], 2, 3)
        );
        assert_eq!(depths, rows.concat());
        for (i, row) in rows.iter().enumerate() {
            for (j, d) in row.iter().enumerate() {
                let (x, y) = (10.0 + 2.0 * i as f64, -4.0 + 5.0 * j as f64);
                assert_eq!(floor.z_max(x, y), Some(*d), "node ({i}, {j})");
                assert_eq!(depths[i * ncols + j], *d);
            }
        }
    }

    #[test]
    fn a_flat_floor_and_a_plane() {
        let flat = SeafloorSection {
            depth_m: Some(12.0),
            ..grid_section(Vec::new())
        };
        let flat = SeafloorSection {
            origin: None,
            cell_m: None,
            depths_m: None,
            ..flat
        };
        let floor = seafloor(&flat).unwrap();
        assert_eq!(floor, Seafloor::Flat { depth: 12.0 });
        assert_eq!(
            SeafloorGeometry::of(&floor),
            Some(SeafloorGeometry::Flat { depth: 12.0 })
        );
        assert_eq!(SeafloorGeometry::of(&Seafloor::None), None);
        let plane = SeafloorSection {
            depth_m: Some(10.0),
            origin: Some([0.0, 0.0]),
            cell_m: None,
            depths_m: None,
            slope: Some([0.1, -0.05]),
            extent: Some([0.0, 20.0, 0.0, 40.0]),
        };
        let floor = seafloor(&plane).unwrap();
        assert_eq!(floor.z_max(20.0, 40.0), Some(10.0 + 2.0 - 2.0));
        assert_eq!(floor.z_max(20.0, 0.0), Some(12.0));
    }
}
