//! Everything a drop writes into its output folder: CSV time series, JSON summary, PNG plots,
//! force-chain pictures and VTK frames.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use dem_scenarios::analysis::fits::polyfit;
use dem_scenarios::analysis::force_pdf::force_histogram;
use dem_scenarios::drop::DropRun;
use dem_scenarios::drop_summary::{force_spectrum, DropSummary};

use crate::plots::{force_chain_picture, xy_plot, Scale, Series};
use crate::vtk::{write_series, Frame};

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Writes the CSV and JSON outputs (cheap, always done first so a plotting failure loses
/// nothing). Returns the files written.
pub fn write_data(dir: &Path, run: &DropRun, summary: &DropSummary) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let rec = run.record();
    let mut files = Vec::new();
    let mut s = format!("{}\n", dem_scenarios::drop::SAMPLE_CSV_HEADER);
    for r in &rec.samples {
        let _ = writeln!(s, "{}", r.csv_row());
    }
    files.push(dir.join("timeseries.csv"));
    write(files.last().expect("pushed"), &s)?;
    let mut s = String::from("t_s,grain_id,force_y_n,depth_m\n");
    for c in &rec.projectile_contacts {
        let _ = writeln!(
            s,
            "{:.6e},{},{:.6e},{:.6e}",
            c.t_s, c.grain_id, c.force_y_n, c.depth_m
        );
    }
    files.push(dir.join("projectile_contacts.csv"));
    write(files.last().expect("pushed"), &s)?;
    let mut s = String::from("target_time_s,t_s,normal_force_n,elastic_force_n\n");
    for f in &rec.force_samples {
        for (n, e) in f.normal_n.iter().zip(&f.elastic_n) {
            let _ = writeln!(s, "{},{:.6e},{:.6e},{:.6e}", f.target_time_s, f.t_s, n, e);
        }
    }
    files.push(dir.join("force_samples.csv"));
    write(files.last().expect("pushed"), &s)?;
    if let Some(spec) = force_spectrum(run) {
        let mut s = String::from("frequency_hz,psd_n2_per_hz\n");
        for (f, p) in spec.frequency_hz.iter().zip(&spec.power) {
            let _ = writeln!(s, "{f:.6e},{p:.6e}");
        }
        files.push(dir.join("psd.csv"));
        write(files.last().expect("pushed"), &s)?;
    }
    files.push(dir.join("summary.json"));
    write(
        files.last().expect("pushed"),
        &serde_json::to_string_pretty(summary)?,
    )?;
    Ok(files)
}

/// Writes the PNG plots, force-chain pictures and (if `vtk`) the VTK frames.
pub fn write_plots(
    dir: &Path,
    run: &DropRun,
    summary: &DropSummary,
    vtk: bool,
) -> Result<Vec<PathBuf>> {
    let rec = run.record();
    let mut files = Vec::new();
    let v0_cm = summary.v0_m_per_s * 100.0;
    let t: Vec<f64> = rec.samples.iter().map(|s| s.t_s).collect();
    let series = |f: &dyn Fn(&dem_scenarios::drop::DropSample) -> f64| -> Vec<(f64, f64)> {
        rec.samples.iter().map(|s| (s.t_s, f(s))).collect()
    };
    if t.len() > 2 {
        let window = summary.kinematics.as_ref().map(|k| k.window_s);
        let fit_curve = |deg: usize, values: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
            let Some([a, b]) = window else {
                return Vec::new();
            };
            let (tw, yw): (Vec<f64>, Vec<f64>) = values
                .iter()
                .copied()
                .filter(|(t, _)| *t >= a && *t <= b)
                .unzip();
            polyfit(&tw, &yw, deg)
                .map(|f| tw.iter().map(|&t| (t, f.eval(t))).collect())
                .unwrap_or_default()
        };
        // (file, title, y label, values, fit degree, fit label)
        let fitted = [
            (
                "depth.png",
                format!("Projectile depth z(t), v0 = {v0_cm:.0} cm/s"),
                "depth below surface (cm)",
                series(&|s| s.depth_m * 100.0),
                2,
                format!("parabola fit, A/g = {:.3}", summary.accel_over_g_parabola),
            ),
            (
                "velocity.png",
                format!("Projectile velocity v(t), v0 = {v0_cm:.0} cm/s"),
                "downward speed (cm/s)",
                series(&|s| s.velocity_m_per_s * 100.0),
                1,
                format!("linear fit, A/g = {:.3}", summary.accel_over_g_linear),
            ),
        ];
        for (file, title, y_label, values, degree, fit_label) in fitted {
            let fit = fit_curve(degree, values.clone());
            files.push(dir.join(file));
            xy_plot(
                files.last().expect("pushed"),
                &title,
                "t (s)",
                y_label,
                &[
                    Series {
                        label: "simulation",
                        points: values,
                        dots: false,
                    },
                    Series {
                        label: &fit_label,
                        points: fit,
                        dots: false,
                    },
                ],
                Scale::Linear,
            )?;
        }
        files.push(dir.join("force.png"));
        xy_plot(
            files.last().expect("pushed"),
            "Grain force on the projectile F_y(t) (10 µs blocks, gravity excluded)",
            "t (s)",
            "F_y (N)",
            &[Series {
                label: "",
                points: series(&|s| s.force_y_n),
                dots: false,
            }],
            Scale::Linear,
        )?;
    }
    if let Some(spec) = force_spectrum(run) {
        let pts: Vec<(f64, f64)> = spec
            .frequency_hz
            .iter()
            .copied()
            .zip(spec.power.iter().copied())
            .filter(|(f, _)| *f > 0.0)
            .collect();
        let mut all = vec![Series {
            label: "Welch PSD of F_y, 0.02-0.15 s",
            points: pts.clone(),
            dots: false,
        }];
        let label;
        if let Some(fit) = summary.psd_fits.first() {
            // reference line with the fitted exponent through the band's geometric-mean point
            let band: Vec<&(f64, f64)> = pts
                .iter()
                .filter(|(f, _)| *f >= fit.f_min_hz && *f <= fit.f_max_hz)
                .collect();
            if !band.is_empty() {
                let lf = band.iter().map(|p| p.0.log10()).sum::<f64>() / band.len() as f64;
                let lp = band.iter().map(|p| p.1.log10()).sum::<f64>() / band.len() as f64;
                let line = [fit.f_min_hz, fit.f_max_hz]
                    .iter()
                    .map(|&f| (f, 10f64.powf(lp - fit.exponent * (f.log10() - lf))))
                    .collect();
                label = format!(
                    "fit f^-{:.2} ({:.0} Hz - {:.0} Hz)",
                    fit.exponent, fit.f_min_hz, fit.f_max_hz
                );
                all.push(Series {
                    label: &label,
                    points: line,
                    dots: false,
                });
            }
        }
        files.push(dir.join("psd.png"));
        xy_plot(
            files.last().expect("pushed"),
            "Power spectrum of the drag force (PC04 Fig. 3 inset)",
            "f (Hz)",
            "PSD (N^2/Hz)",
            &all,
            Scale::LogLog,
        )?;
    }
    if !rec.projectile_contacts.is_empty() {
        let mut ids: Vec<u32> = rec.projectile_contacts.iter().map(|c| c.grain_id).collect();
        ids.sort_unstable();
        ids.dedup();
        let labels: Vec<String> = ids.iter().map(|id| format!("grain {id}")).collect();
        let all: Vec<Series<'_>> = ids
            .iter()
            .zip(&labels)
            .map(|(id, label)| Series {
                label: label.as_str(),
                points: rec
                    .projectile_contacts
                    .iter()
                    .filter(|c| c.grain_id == *id)
                    .map(|c| (c.t_s, c.force_y_n))
                    .collect(),
                dots: true,
            })
            .collect();
        files.push(dir.join("fig4_contacts.png"));
        xy_plot(
            files.last().expect("pushed"),
            "Per-grain y force on the projectile (PC04 Fig. 4)",
            "t (s)",
            "F_y (N)",
            &all,
            Scale::Linear,
        )?;
    }
    if !rec.force_samples.is_empty() {
        let labels: Vec<String> = summary
            .force_pdfs
            .iter()
            .map(|p| format!("t = {:.2} s ({} contacts)", p.t_s, p.contacts))
            .collect();
        let all: Vec<Series<'_>> = summary
            .force_pdfs
            .iter()
            .zip(&labels)
            .map(|(p, label)| {
                let points = force_histogram(&rec.pooled_normal_forces(p.t_s))
                    .iter()
                    .filter(|b| b.count >= 3)
                    .map(|b| (b.force_mn, b.density_per_mn.ln()))
                    .collect();
                Series {
                    label: label.as_str(),
                    points,
                    dots: true,
                }
            })
            .collect();
        files.push(dir.join("force_pdf.png"));
        xy_plot(
            files.last().expect("pushed"),
            "Normal-force PDF in the 1.5 D half-disk (PC04 Fig. 5)",
            "F (mN)",
            "ln P (1/mN)",
            &all,
            Scale::Linear,
        )?;
    }
    let proj = run.projectile_index();
    for pic in &rec.pictures {
        files.push(dir.join(format!("forces_t{:.3}.png", pic.t_s)));
        force_chain_picture(
            files.last().expect("pushed"),
            &format!("Summed normal force per grain at t = {:.3} s (PC04 Fig. 1 style; black = 99th percentile)", pic.t_s),
            &pic.x_m,
            &pic.y_m,
            &pic.radius_m,
            &pic.force_sum_n,
            Some(proj),
        )?;
    }
    if vtk && !rec.pictures.is_empty() {
        let vdir = dir.join("vtk");
        std::fs::create_dir_all(&vdir)?;
        let species: Vec<Vec<f64>> = rec
            .pictures
            .iter()
            .map(|p| p.species.iter().map(|&s| s as f64).collect())
            .collect();
        let frames: Vec<Frame<'_>> = rec
            .pictures
            .iter()
            .zip(&species)
            .map(|(p, sp)| Frame {
                time_s: p.t_s,
                x: &p.x_m,
                y: &p.y_m,
                scalars: vec![
                    ("radius_m", &p.radius_m),
                    ("species", sp),
                    ("normal_force_sum_n", &p.force_sum_n),
                ],
            })
            .collect();
        files.push(write_series(&vdir, "drop", &frames)?);
    }
    Ok(files)
}
