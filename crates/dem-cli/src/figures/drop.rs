//! The figures of one drop, one function per figure, named after PC04's numbering where the
//! figure is one of the paper's: trajectories (Fig. 2), drag force and its spectrum (Fig. 3),
//! per-grain forces on the projectile (Fig. 4), force PDFs (Fig. 5), force-chain pictures
//! (Fig. 1) and VTK frames. Each reads the run and the [`DropAnalysis`] computed once.

use std::path::{Path, PathBuf};

use anyhow::Result;
use dem_core::law::ContactLaw;
use dem_scenarios::analysis::fits::polyfit;
use dem_scenarios::analysis::force_pdf::force_histogram;
use dem_scenarios::analysis::psd::Spectrum;
use dem_scenarios::drop::{DropRun, DropSample};
use dem_scenarios::drop_summary::DropSummary;

use crate::figures::force_chains::force_chain_picture;
use crate::figures::xy_plot::{xy_plot, Scale, Series};
use crate::output::{
    DropAnalysis, CONTACTS_PNG, DEPTH_PNG, FORCE_PDF_PNG, FORCE_PNG, PSD_PNG, VELOCITY_PNG,
};
use crate::vtk::{write_series, Frame};

/// Writes every figure of the run (and, if `vtk`, the VTK frames). Returns the files written.
pub fn write_figures<L: ContactLaw>(
    dir: &Path,
    run: &DropRun<L>,
    analysis: &DropAnalysis,
    vtk: bool,
) -> Result<Vec<PathBuf>> {
    let summary = &analysis.summary;
    let mut files = Vec::new();
    if run.record().samples.len() > 2 {
        files.extend(fig2_trajectories(dir, run, summary)?);
        files.push(fig3_drag_force(dir, run)?);
    }
    if let Some(spec) = &analysis.spectrum {
        files.push(fig3_spectrum(dir, spec, summary)?);
    }
    if !run.record().projectile_contacts.is_empty() {
        files.push(fig4_contact_forces(dir, run)?);
    }
    if !run.record().force_samples.is_empty() {
        files.push(fig5_force_pdf(dir, run, summary)?);
    }
    files.extend(fig1_force_chains(dir, run)?);
    if vtk && !run.record().pictures.is_empty() {
        files.push(vtk_frames(dir, run)?);
    }
    Ok(files)
}

/// (t, f(sample)) over the run's samples.
fn sample_series<L: ContactLaw>(
    run: &DropRun<L>,
    f: impl Fn(&DropSample) -> f64,
) -> Vec<(f64, f64)> {
    run.record().samples.iter().map(|s| (s.t_s, f(s))).collect()
}

/// Least-squares polynomial of `degree` through the points inside the penetration window,
/// evaluated at those points (empty without a window or fit).
fn window_fit(window: Option<[f64; 2]>, values: &[(f64, f64)], degree: usize) -> Vec<(f64, f64)> {
    let Some([a, b]) = window else {
        return Vec::new();
    };
    let (tw, yw): (Vec<f64>, Vec<f64>) = values
        .iter()
        .copied()
        .filter(|(t, _)| *t >= a && *t <= b)
        .unzip();
    polyfit(&tw, &yw, degree)
        .map(|f| tw.iter().map(|&t| (t, f.eval(t))).collect())
        .unwrap_or_default()
}

/// PC04 Fig. 2: z(t) with the parabola fit and v(t) with the linear fit over the window.
fn fig2_trajectories<L: ContactLaw>(
    dir: &Path,
    run: &DropRun<L>,
    summary: &DropSummary,
) -> Result<Vec<PathBuf>> {
    let v0_cm = summary.v0_m_per_s * 100.0;
    let window = summary.kinematics.as_ref().map(|k| k.window_s);
    // (file, title, y label, values, fit degree, fit label)
    let panels = [
        (
            DEPTH_PNG,
            format!("Projectile depth z(t), v0 = {v0_cm:.0} cm/s"),
            "depth below surface (cm)",
            sample_series(run, |s| s.depth_m * 100.0),
            2,
            format!("parabola fit, A/g = {:.3}", summary.accel_over_g_parabola),
        ),
        (
            VELOCITY_PNG,
            format!("Projectile velocity v(t), v0 = {v0_cm:.0} cm/s"),
            "downward speed (cm/s)",
            sample_series(run, |s| s.velocity_m_per_s * 100.0),
            1,
            format!("linear fit, A/g = {:.3}", summary.accel_over_g_linear),
        ),
    ];
    let mut files = Vec::new();
    for (file, title, y_label, values, degree, fit_label) in panels {
        let fit = window_fit(window, &values, degree);
        let path = dir.join(file);
        xy_plot(
            &path,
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
        files.push(path);
    }
    Ok(files)
}

/// PC04 Fig. 3: the grains' force on the projectile, F_y(t).
fn fig3_drag_force<L: ContactLaw>(dir: &Path, run: &DropRun<L>) -> Result<PathBuf> {
    let path = dir.join(FORCE_PNG);
    xy_plot(
        &path,
        "Grain force on the projectile F_y(t) (10 µs blocks, gravity excluded)",
        "t (s)",
        "F_y (N)",
        &[Series {
            label: "",
            points: sample_series(run, |s| s.force_y_n),
            dots: false,
        }],
        Scale::Linear,
    )?;
    Ok(path)
}

/// PC04 Fig. 3 inset: the Welch spectrum of F_y with a reference line of the fitted exponent
/// through the fit band's geometric-mean point.
fn fig3_spectrum(dir: &Path, spec: &Spectrum, summary: &DropSummary) -> Result<PathBuf> {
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
    let path = dir.join(PSD_PNG);
    xy_plot(
        &path,
        "Power spectrum of the drag force (PC04 Fig. 3 inset)",
        "f (Hz)",
        "PSD (N^2/Hz)",
        &all,
        Scale::LogLog,
    )?;
    Ok(path)
}

/// PC04 Fig. 4: the y force of each grain touching the projectile, one series per grain.
fn fig4_contact_forces<L: ContactLaw>(dir: &Path, run: &DropRun<L>) -> Result<PathBuf> {
    let contacts = &run.record().projectile_contacts;
    let mut ids: Vec<u32> = contacts.iter().map(|c| c.grain_id).collect();
    ids.sort_unstable();
    ids.dedup();
    let labels: Vec<String> = ids.iter().map(|id| format!("grain {id}")).collect();
    let all: Vec<Series<'_>> = ids
        .iter()
        .zip(&labels)
        .map(|(id, label)| Series {
            label: label.as_str(),
            points: contacts
                .iter()
                .filter(|c| c.grain_id == *id)
                .map(|c| (c.t_s, c.force_y_n))
                .collect(),
            dots: true,
        })
        .collect();
    let path = dir.join(CONTACTS_PNG);
    xy_plot(
        &path,
        "Per-grain y force on the projectile (PC04 Fig. 4)",
        "t (s)",
        "F_y (N)",
        &all,
        Scale::Linear,
    )?;
    Ok(path)
}

/// PC04 Fig. 5: ln P(F) of the normal forces in the half-disk at each sampling time (bins
/// with at least 3 counts in a single run).
fn fig5_force_pdf<L: ContactLaw>(
    dir: &Path,
    run: &DropRun<L>,
    summary: &DropSummary,
) -> Result<PathBuf> {
    let rec = run.record();
    let labels: Vec<String> = summary
        .force_pdfs
        .iter()
        .map(|p| format!("t = {:.2} s ({} contacts)", p.t_s, p.contacts))
        .collect();
    let all: Vec<Series<'_>> = summary
        .force_pdfs
        .iter()
        .zip(&labels)
        .map(|(p, label)| Series {
            label: label.as_str(),
            points: force_histogram(&rec.pooled_normal_forces(p.t_s))
                .iter()
                .filter(|b| b.count >= 3)
                .map(|b| (b.force_mn, b.density_per_mn.ln()))
                .collect(),
            dots: true,
        })
        .collect();
    let path = dir.join(FORCE_PDF_PNG);
    xy_plot(
        &path,
        "Normal-force PDF in the 1.5 D half-disk (PC04 Fig. 5)",
        "F (mN)",
        "ln P (1/mN)",
        &all,
        Scale::Linear,
    )?;
    Ok(path)
}

/// PC04 Fig. 1: grains shaded by their summed normal force at each picture time.
fn fig1_force_chains<L: ContactLaw>(dir: &Path, run: &DropRun<L>) -> Result<Vec<PathBuf>> {
    let proj = run.projectile_index();
    let mut files = Vec::new();
    for pic in &run.record().pictures {
        let path = dir.join(format!("forces_t{:.3}.png", pic.t_s));
        force_chain_picture(
            &path,
            &format!(
                "Summed normal force per grain at t = {:.3} s (PC04 Fig. 1 style; black = 99th percentile)",
                pic.t_s
            ),
            &pic.x_m,
            &pic.y_m,
            &pic.radius_m,
            &pic.force_sum_n,
            Some(proj),
        )?;
        files.push(path);
    }
    Ok(files)
}

/// The picture frames as a VTK series (`vtk/drop.pvd` and one file a frame) for ParaView.
fn vtk_frames<L: ContactLaw>(dir: &Path, run: &DropRun<L>) -> Result<PathBuf> {
    let pictures = &run.record().pictures;
    let vdir = dir.join("vtk");
    dem_scenarios::files::create_folder(&vdir)?;
    let species: Vec<Vec<f64>> = pictures
        .iter()
        .map(|p| p.species.iter().map(|&s| s as f64).collect())
        .collect();
    let frames: Vec<Frame<'_>> = pictures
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
    write_series(&vdir, "drop", &frames)
}
