//! The speed-against-accuracy chart, drawn once for any plotters backend
//! (SVG and PNG): one panel per scene, log–log axes with numeric ticks,
//! each method a numbered point with a whisker up to its largest error,
//! the Pareto front joined, the automatic mode's points marked, and the
//! key (number → method) in the last panel. Labels are placed so that
//! none overlaps another label or a point.

use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One measured method on one scene.
pub struct Measured<'a> {
    pub scene: &'a str,
    pub method: &'a str,
    /// Time per shaded fragment, ns.
    pub ns: f64,
    /// RMS error over the image, 8-bit steps (for the depth panel, the
    /// share of wrong pixels in %).
    pub rms: f64,
    /// Largest error at any pixel, same units.
    pub max: f64,
}

/// Panel grid: scenes fill it row by row; the key takes the cell after.
pub const COLS: usize = 3;
pub const PANEL: (u32, u32) = (640, 480);

/// The chart's size for `scenes` scenes plus the key.
pub fn size(scenes: usize) -> (u32, u32) {
    let rows = (scenes + 1).div_ceil(COLS) as u32;
    (PANEL.0 * COLS as u32, PANEL.1 * rows)
}

/// The methods in order of first appearance: their key numbers (1-based).
pub fn key(points: &[Measured]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for p in points {
        if !names.iter().any(|n| n == p.method) {
            names.push(p.method.to_string());
        }
    }
    names
}

fn is_auto(method: &str) -> bool {
    method.contains("auto")
}

/// Pareto front of a panel: no other point both faster and more accurate.
fn front<'a>(pts: &[&'a Measured<'a>]) -> Vec<&'a Measured<'a>> {
    let mut f: Vec<&Measured> = pts
        .iter()
        .copied()
        .filter(|p| !pts.iter().any(|q| q.ns < p.ns && q.rms < p.rms))
        .collect();
    f.sort_by(|a, b| a.ns.total_cmp(&b.ns));
    f
}

/// Axis range over `vals` for a log axis: a little margin either side,
/// whole decades not required.
fn log_range(lo: f64, hi: f64) -> core::ops::Range<f64> {
    let (lo, hi) = (lo.max(1e-3), hi.max(lo * 1.5));
    lo / 1.35..hi * 1.35
}

/// A log axis over `r` with its ticks at 1, 2 and 5 times the powers of
/// ten inside it, or at every integer multiple where those are too few.
fn log_axis(r: core::ops::Range<f64>) -> WithKeyPoints<LogCoord<f64>> {
    let ticks = |mantissas: &[f64]| -> Vec<f64> {
        let (e0, e1) = (r.start.log10().floor() as i32, r.end.log10().ceil() as i32);
        (e0..=e1)
            .flat_map(|e| mantissas.iter().map(move |m| m * 10f64.powi(e)))
            .filter(|v| r.contains(v))
            .collect()
    };
    let mut t = ticks(&[1.0, 2.0, 5.0]);
    if t.len() < 3 {
        t = ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    }
    r.log_scale().with_key_points(t)
}

/// A tick label: no trailing zeros, enough decimals for values below 1.
fn tick(v: &f64) -> String {
    if *v >= 1.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.*}", (-v.log10().floor()) as usize)
    }
}

#[derive(Clone, Copy)]
struct Box2 {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl Box2 {
    fn hits(&self, o: &Box2) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

/// Draws the whole chart on `root`.
pub fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    points: &[Measured],
    scenes: &[&str],
    font: &str,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let names = key(points);
    let rows = (scenes.len() + 1).div_ceil(COLS);
    let panels = root.split_evenly((rows, COLS));
    let blue = RGBColor(40, 80, 200);
    let green = RGBColor(20, 150, 60);
    let red = RGBColor(210, 40, 40);
    let whisker = RGBColor(170, 170, 170);
    for (panel, scene) in panels.iter().zip(scenes) {
        let pts: Vec<&Measured> = points.iter().filter(|p| p.scene == *scene).collect();
        if pts.is_empty() {
            continue;
        }
        let fold = |f: fn(&Measured) -> f64, init: f64, g: fn(f64, f64) -> f64| pts.iter().map(|p| f(p)).fold(init, g);
        let (tmin, tmax) = (fold(|p| p.ns, f64::MAX, f64::min), fold(|p| p.ns, 0.0, f64::max));
        let (emin, emax) = (fold(|p| p.rms, f64::MAX, f64::min), fold(|p| p.max, 0.0, f64::max));
        let depth = scene.contains("depth");
        let y_desc = if depth {
            "pixels wrong, % (0 sits on the axis)"
        } else {
            "error, 8-bit steps: RMS (dot), max (whisker)"
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(*scene, (font, 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(
                log_axis(log_range(tmin, tmax)),
                log_axis(log_range(emin.max(0.01), emax)),
            )?;
        chart
            .configure_mesh()
            .x_desc("time per fragment, ns (log)")
            .y_desc(y_desc)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((font, 13))
            .axis_desc_style((font, 14))
            .max_light_lines(0)
            .bold_line_style(RGBColor(228, 228, 228))
            .draw()?;
        let y_floor = log_range(emin.max(0.01), emax).start;
        let at = |p: &Measured| (p.ns, p.rms.max(y_floor));
        // Whiskers: from the RMS up to the largest error.
        for p in &pts {
            chart.draw_series(LineSeries::new(
                [at(p), (p.ns, p.max.max(y_floor))],
                whisker.stroke_width(1),
            ))?;
        }
        let f = front(&pts);
        chart.draw_series(LineSeries::new(f.iter().map(|p| at(p)), red.stroke_width(2)))?;
        for p in &pts {
            if is_auto(p.method) {
                chart.draw_series(std::iter::once(TriangleMarker::new(at(p), 7, green.filled())))?;
            } else {
                chart.draw_series(std::iter::once(Circle::new(at(p), 4, blue.filled())))?;
            }
        }
        // Labels: each point's key number, beside it where it overlaps no
        // point and no label placed before it; a leader line when pushed
        // away.
        let mut taken: Vec<Box2> = pts
            .iter()
            .map(|p| {
                let (x, y) = chart.backend_coord(&at(p));
                Box2 {
                    x0: x - 5,
                    y0: y - 5,
                    x1: x + 5,
                    y1: y + 5,
                }
            })
            .collect();
        let area = {
            let (x, y) = chart.plotting_area().get_base_pixel();
            let (w, h) = chart.plotting_area().dim_in_pixel();
            Box2 {
                x0: x,
                y0: y,
                x1: x + w as i32,
                y1: y + h as i32,
            }
        };
        let style = TextStyle::from((font, 13).into_font()).color(&BLACK);
        let mut order: Vec<&&Measured> = pts.iter().collect();
        // Points on the front first: they get the closest places.
        order.sort_by_key(|p| !f.iter().any(|q| q.method == p.method));
        for p in order {
            let n = names.iter().position(|m| m == p.method).map_or(0, |i| i + 1);
            let label = n.to_string();
            let (tw, th) = root.estimate_text_size(&label, &style)?;
            let (tw, th) = (tw as i32, th as i32);
            let (x, y) = chart.backend_coord(&at(p));
            let mut chosen = None;
            'search: for r in [7, 12, 18, 26, 36, 48, 62] {
                for k in 0..16 {
                    let a = k as f64 * std::f64::consts::PI / 8.0;
                    let (cx, cy) = (x + (r as f64 * a.cos()) as i32, y - (r as f64 * a.sin()) as i32);
                    // The box's corner nearest the point sits at the candidate.
                    let bx = if a.cos() >= -0.01 { cx } else { cx - tw };
                    let by = if a.sin() >= -0.01 { cy - th } else { cy };
                    // Three pixels of air, so that two numbers never read as one.
                    let b = Box2 {
                        x0: bx - 3,
                        y0: by - 2,
                        x1: bx + tw + 3,
                        y1: by + th + 2,
                    };
                    let inside = b.x0 >= area.x0 && b.x1 <= area.x1 && b.y0 >= area.y0 && b.y1 <= area.y1;
                    if inside && !taken.iter().any(|t| t.hits(&b)) {
                        chosen = Some((b, r));
                        break 'search;
                    }
                }
            }
            let Some((b, r)) = chosen else {
                continue;
            };
            taken.push(b);
            if r > 12 {
                let (lx, ly) = ((b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2);
                root.draw(&PathElement::new([(x, y), (lx, ly)], whisker))?;
            }
            root.draw(&Text::new(label, (b.x0 + 3, b.y0 + 2), style.clone()))?;
        }
    }
    // The key, in the cell after the last scene.
    if let Some(cell) = panels.get(scenes.len()) {
        let title = TextStyle::from((font, 18).into_font()).color(&BLACK);
        let entry = TextStyle::from((font, 13).into_font()).color(&BLACK);
        cell.draw(&Text::new("Key", (16, 12), title))?;
        let legend = [
            ("●  a method (number: the list below)", blue),
            ("▲  the automatic mode, Textured::auto", green),
            ("—  the Pareto front (nothing faster is more accurate)", red),
            ("|   whisker: from the RMS error up to the worst pixel", whisker),
        ];
        for (i, (s, c)) in legend.iter().enumerate() {
            cell.draw(&Text::new(*s, (16, 40 + 18 * i as i32), entry.color(c)))?;
        }
        let top = 40 + 18 * legend.len() as i32 + 10;
        let per_col = ((PANEL.1 as i32 - top - 10) / 16).max(1) as usize;
        for (i, n) in names.iter().enumerate() {
            let (col, row) = (i / per_col, i % per_col);
            let s = format!("{:>2}  {}", i + 1, n);
            cell.draw(&Text::new(
                s,
                (16 + 300 * col as i32, top + 16 * row as i32),
                entry.clone(),
            ))?;
        }
    }
    root.present()?;
    Ok(())
}
