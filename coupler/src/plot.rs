//! Minimal PNG line plots for `coupler replay plot`.
//!
//! Written with the `png` crate (image-rs) and a small built-in 5x7 bitmap
//! font, so plotting needs no system fonts and no font crate. Linear or
//! log-log axes; a title, axis labels and min/max tick values.

use anyhow::Context;
use std::path::Path;

const W: usize = 800;
const H: usize = 500;
const ML: usize = 90; // left margin
const MR: usize = 20;
const MT: usize = 40;
const MB: usize = 60;

/// One series to draw.
pub struct Series<'a> {
    /// x values.
    pub x: &'a [f64],
    /// y values.
    pub y: &'a [f64],
    /// RGB colour.
    pub colour: [u8; 3],
}

/// 5x7 glyphs, rows top to bottom, bit 4 = leftmost column.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C],
        '-' => [0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00],
        '+' => [0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00],
        '_' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        '/' => [0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10],
        ':' => [0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00],
        '=' => [0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00],
        ',' => [0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08],
        'a' => [0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F],
        'b' => [0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E],
        'c' => [0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E],
        'd' => [0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F],
        'e' => [0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E],
        'f' => [0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08],
        'g' => [0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x0E],
        'h' => [0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11],
        'i' => [0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E],
        'j' => [0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C],
        'k' => [0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12],
        'l' => [0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'm' => [0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11],
        'n' => [0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11],
        'o' => [0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E],
        'p' => [0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10],
        'q' => [0x00, 0x00, 0x0D, 0x13, 0x0F, 0x01, 0x01],
        'r' => [0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10],
        's' => [0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E],
        't' => [0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06],
        'u' => [0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D],
        'v' => [0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'w' => [0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A],
        'x' => [0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11],
        'y' => [0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E],
        'z' => [0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F],
        _ => [0; 7],
    }
}

struct Canvas {
    px: Vec<u8>,
}

impl Canvas {
    fn new() -> Self {
        Self { px: vec![255; W * H * 3] }
    }
    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < W && (y as usize) < H {
            let k = (y as usize * W + x as usize) * 3;
            self.px[k..k + 3].copy_from_slice(&c);
        }
    }
    fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: [u8; 3]) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).clamp(1, 4 * W);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let x = x0 + t * (x1 - x0);
            let y = y0 + t * (y1 - y0);
            self.set(x.round() as i64, y.round() as i64, c);
            self.set(x.round() as i64, y.round() as i64 + 1, c);
        }
    }
    fn text(&mut self, x: usize, y: usize, s: &str, scale: usize) {
        let mut cx = x;
        for ch in s.chars() {
            let g = glyph(ch.to_ascii_lowercase());
            for (r, row) in g.iter().enumerate() {
                for col in 0..5 {
                    if row & (0x10 >> col) != 0 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                self.set((cx + col * scale + dx) as i64, (y + r * scale + dy) as i64, [0, 0, 0]);
                            }
                        }
                    }
                }
            }
            cx += 6 * scale;
        }
    }
}

fn fmt(v: f64) -> String {
    format!("{v:.3e}")
}

/// Writes a PNG plot of `series` to `path`. With `log_log`, only positive
/// values are drawn and both axes are logarithmic.
pub fn plot(path: &Path, title: &str, xlabel: &str, ylabel: &str, series: &[Series], log_log: bool) -> anyhow::Result<()> {
    plot_with_legend(path, title, xlabel, ylabel, series, log_log, &[])
}

/// [`plot`] with a legend (one label and colour a line, top right) and a
/// marker at every point (`coupler bench`'s work-precision plot). Without a
/// legend there are no markers.
pub fn plot_with_legend(
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    log_log: bool,
    legend: &[(&str, [u8; 3])],
) -> anyhow::Result<()> {
    let tx = |v: f64| if log_log { v.log10() } else { v };
    let pts: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_log || (**x > 0.0 && **y > 0.0)))
                .map(|(x, y)| (tx(*x), tx(*y)))
                .collect()
        })
        .collect();
    let all: Vec<(f64, f64)> = pts.iter().flatten().copied().collect();
    let mut c = Canvas::new();
    c.text(ML, 12, title, 2);
    let (x0, y0, x1, y1) = (ML as f64, (H - MB) as f64, (W - MR) as f64, MT as f64);
    c.line(x0, y0, x1, y0, [0, 0, 0]);
    c.line(x0, y0, x0, y1, [0, 0, 0]);
    if !all.is_empty() {
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in &all {
            xmin = xmin.min(*x);
            xmax = xmax.max(*x);
            ymin = ymin.min(*y);
            ymax = ymax.max(*y);
        }
        if xmax <= xmin {
            xmax = xmin + 1.0;
        }
        if ymax <= ymin {
            let d = if ymin == 0.0 { 1.0 } else { ymin.abs() * 1e-3 };
            ymin -= d;
            ymax += d;
        }
        if !legend.is_empty() {
            // Room for the markers at the edges and for the legend above the data.
            let (dx, dy) = (0.05 * (xmax - xmin), ymax - ymin);
            xmin -= dx;
            xmax += dx;
            ymin -= 0.05 * dy;
            let rows = (11 * legend.len() + 8) as f64 / (H - MT - MB) as f64;
            ymax += dy * (0.05 + rows.min(0.6)) / (1.0 - rows.min(0.6));
        }
        let sx = |x: f64| x0 + (x - xmin) / (xmax - xmin) * (x1 - x0);
        let sy = |y: f64| y0 - (y - ymin) / (ymax - ymin) * (y0 - y1);
        for (s, p) in series.iter().zip(&pts) {
            for w in p.windows(2) {
                c.line(sx(w[0].0), sy(w[0].1), sx(w[1].0), sy(w[1].1), s.colour);
            }
            if p.len() == 1 {
                c.line(sx(p[0].0) - 2.0, sy(p[0].1), sx(p[0].0) + 2.0, sy(p[0].1), s.colour);
            }
            if !legend.is_empty() {
                for &(x, y) in p {
                    let (x, y) = (sx(x), sy(y));
                    c.line(x - 4.0, y - 4.0, x + 4.0, y + 4.0, s.colour);
                    c.line(x - 4.0, y + 4.0, x + 4.0, y - 4.0, s.colour);
                }
            }
        }
        let un = |v: f64| if log_log { 10f64.powf(v) } else { v };
        c.text(ML - 4, H - MB + 8, &fmt(un(xmin)), 1);
        let xs = fmt(un(xmax));
        c.text(W - MR - 6 * xs.len(), H - MB + 8, &xs, 1);
        c.text(4, H - MB - 8, &fmt(un(ymin)), 1);
        c.text(4, MT, &fmt(un(ymax)), 1);
    }
    for (i, (label, colour)) in legend.iter().enumerate() {
        let y = MT + 4 + 11 * i;
        let x = W - MR - 6 * label.len() - 24;
        c.line(x as f64, y as f64 + 3.0, x as f64 + 14.0, y as f64 + 3.0, *colour);
        c.text(x + 18, y, label, 1);
    }
    let xl = if log_log { format!("{xlabel} (log)") } else { xlabel.to_string() };
    c.text(ML + (W - ML - MR) / 2 - 6 * xl.len(), H - 30, &xl, 2);
    let yl = if log_log { format!("{ylabel} (log)") } else { ylabel.to_string() };
    c.text(4, MT - 16, &yl, 1);
    let file = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), W as u32, H as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.add_text_chunk("Title".into(), title.into())?;
    let mut w = enc.write_header()?;
    w.write_image_data(&c.px)?;
    w.finish()?;
    Ok(())
}
