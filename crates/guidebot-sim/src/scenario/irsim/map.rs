//! A world's `obstacle_map` image as fixed obstacles: IR-SIM's occupancy grid (a pixel darker
//! than half grey is occupied, the image spanning the world's extent, every `mdownsample`-th
//! pixel taken), its occupied cells merged into as few rectangles as rows and runs allow, so a
//! map of many thousand cells is a few thousand colliders.

use std::path::{Path, PathBuf};

use serde_yaml_ng::Value;

use super::Refusal;
use super::place::Extent;

/// The largest image read, pixels: a 4096 × 4096 map.
const MAX_PIXELS: u64 = 4096 * 4096;
/// The largest image file read, bytes.
const MAX_BYTES: u64 = 64 << 20;

/// An occupancy grid: `occupied[j * nx + i]` is the cell `i` along x and `j` along y (y up).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub occupied: Vec<bool>,
}

impl Grid {
    /// The grid of an image's grey levels (`grey[row * width + column]`, 0 black to 1 white,
    /// row 0 at the top), every `step`-th pixel of every `step`-th row, as IR-SIM reads it.
    pub(super) fn of_image(grey: &[f32], width: usize, height: usize, step: usize) -> Self {
        let step = step.max(1);
        let (nx, ny) = (width.div_ceil(step), height.div_ceil(step));
        let mut occupied = vec![false; nx * ny];
        for j in 0..ny {
            // IR-SIM's grid is the image transposed and flipped: its y runs up the image.
            let row = (ny - 1 - j) * step;
            for i in 0..nx {
                // 100 · (1 − grey) above 50 is occupied.
                occupied[j * nx + i] = grey[row * width + i * step] < 0.5;
            }
        }
        Self { nx, ny, occupied }
    }

    /// The occupied cells merged into rectangles `[i0, j0, i1, j1]` (cells `i0..i1` by
    /// `j0..j1`): runs along each row, and a run continued up the rows while the rows above
    /// hold the same run.
    pub(super) fn rectangles(&self) -> Vec<[usize; 4]> {
        let mut done: Vec<[usize; 4]> = Vec::new();
        // Rectangles still growing upwards, by their run.
        let mut open: Vec<[usize; 4]> = Vec::new();
        for j in 0..self.ny {
            let row = &self.occupied[j * self.nx..(j + 1) * self.nx];
            let mut runs = Vec::new();
            let mut i = 0;
            while i < self.nx {
                if row[i] {
                    let start = i;
                    while i < self.nx && row[i] {
                        i += 1;
                    }
                    runs.push((start, i));
                } else {
                    i += 1;
                }
            }
            let mut next = Vec::with_capacity(runs.len());
            for (a, b) in runs {
                match open.iter().position(|r| r[0] == a && r[2] == b) {
                    Some(k) => {
                        let mut r = open.swap_remove(k);
                        r[3] = j + 1;
                        next.push(r);
                    }
                    None => next.push([a, j, b, j + 1]),
                }
            }
            done.append(&mut open);
            open = next;
        }
        done.append(&mut open);
        done.sort_unstable_by_key(|r| (r[1], r[0]));
        done
    }
}

/// Where the map image named `name` is: beside the world file, in a `maps` folder beside it,
/// or in one a folder up (IR-SIM looks in its own map folder).
fn find(name: &str, origin: &str) -> Option<PathBuf> {
    let here = Path::new(origin).parent().unwrap_or(Path::new("."));
    let candidates =
        [here.join(name), here.join("maps").join(name), here.join("../maps").join(name)];
    candidates.into_iter().find(|p| p.is_file())
}

/// The grey levels of a PNG file (0 black to 1 white, alpha ignored, as IR-SIM's greyscale
/// conversion does), with its width and height.
fn grey_levels(path: &Path) -> Result<(Vec<f32>, usize, usize), String> {
    let size = std::fs::metadata(path).map_err(|e| format!("cannot read it: {e}"))?.len();
    if size > MAX_BYTES {
        return Err(format!("the file is {size} bytes; at most {MAX_BYTES} are read"));
    }
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read it: {e}"))?;
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader =
        decoder.read_info().map_err(|e| format!("not a PNG image IR-SIM reads: {e}"))?;
    let (width, height) = (reader.info().width, reader.info().height);
    if u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(format!("{width} × {height} pixels; at most {MAX_PIXELS} are read"));
    }
    let mut buffer = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buffer).map_err(|e| format!("a broken PNG image: {e}"))?;
    let channels = frame.color_type.samples();
    let data = &buffer[..frame.buffer_size()];
    let line = frame.line_size;
    let (width, height) = (width as usize, height as usize);
    let mut grey = Vec::with_capacity(width * height);
    for row in 0..height {
        for column in 0..width {
            let px = &data[row * line + column * channels..][..channels];
            let level = match channels {
                1 | 2 => f32::from(px[0]),
                _ => {
                    0.2989 * f32::from(px[0])
                        + 0.5870 * f32::from(px[1])
                        + 0.1140 * f32::from(px[2])
                }
            };
            grey.push(level / 255.0);
        }
    }
    Ok((grey, width, height))
}

/// The `[[obstacles]]` entries of a world's `obstacle_map` (an image's file name), or why not.
pub(super) fn obstacles(
    map: &Value,
    origin: &str,
    extent: Extent,
    downsample: usize,
) -> Result<Vec<String>, Refusal> {
    let field = "world.obstacle_map".to_owned();
    let Some(name) = map.as_str() else {
        let why = match map.get("name").and_then(Value::as_str) {
            Some("perlin") => {
                "Perlin-noise grids are not supported (IR-SIM's noise generator is \
                               not reproduced); give the map as an image"
            }
            _ => "must be the file name of a PNG image",
        };
        return Err((field, why.to_owned()));
    };
    let path = find(name, origin).ok_or_else(|| {
        let why = format!(
            "no image `{name}` beside the world, nor in a `maps` folder beside or above it"
        );
        (field.clone(), why)
    })?;
    let (grey, width, height) =
        grey_levels(&path).map_err(|why| (field.clone(), format!("{}: {why}", path.display())))?;
    let grid = Grid::of_image(&grey, width, height, downsample);
    let rx = (extent.high[0] - extent.low[0]) / grid.nx as f64;
    let ry = (extent.high[1] - extent.low[1]) / grid.ny as f64;
    Ok(grid
        .rectangles()
        .into_iter()
        .map(|[i0, j0, i1, j1]| {
            let (x0, x1) = (extent.low[0] + i0 as f64 * rx, extent.low[0] + i1 as f64 * rx);
            let (y0, y1) = (extent.low[1] + j0 as f64 * ry, extent.low[1] + j1 as f64 * ry);
            format!(
                "kind = \"box\"\ncentre = [{}, {}]\nsize = [{}, {}]",
                ((x0 + x1) / 2.0) as f32,
                ((y0 + y1) / 2.0) as f32,
                (x1 - x0) as f32,
                (y1 - y0) as f32
            )
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_merge_into_rectangles_covering_exactly_the_occupied_ones() {
        // Row 0 is the image's top: the grid's top row (j = 2).
        #[rustfmt::skip]
        let grey = [
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 1.0, 1.0,
            0.0, 0.0, 1.0, 0.0,
        ];
        let grid = Grid::of_image(&grey, 4, 3, 1);
        assert_eq!((grid.nx, grid.ny), (4, 3));
        assert!(grid.occupied[0] && !grid.occupied[2] && grid.occupied[2 * 4 + 3]);
        let rects = grid.rectangles();
        // The two-cell-wide column is one rectangle; the two lone cells at the right two more.
        assert_eq!(rects, vec![[0, 0, 2, 3], [3, 0, 4, 1], [3, 2, 4, 3]]);
        let mut covered = vec![false; 12];
        for [i0, j0, i1, j1] in rects {
            for j in j0..j1 {
                for i in i0..i1 {
                    assert!(!covered[j * 4 + i], "cells are covered once");
                    covered[j * 4 + i] = true;
                }
            }
        }
        assert_eq!(covered, grid.occupied);
    }

    #[test]
    fn downsampling_takes_every_nth_pixel() {
        let grey: Vec<f32> = (0..16).map(|k| if k % 2 == 0 { 0.0 } else { 1.0 }).collect();
        let grid = Grid::of_image(&grey, 4, 4, 2);
        assert_eq!((grid.nx, grid.ny), (2, 2));
        assert!(grid.occupied.iter().all(|o| *o), "the even columns are all black");
    }
}
