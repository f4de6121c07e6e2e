//! `dem run SCENE.toml`: run a scene file and write its outputs.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use dem_core::law::Pc04Law;
use dem_core::world::World;
use dem_scenarios::progress::{Control, ProgressInfo, ProgressSink};
use dem_scenarios::scene_file::SceneFile;

use crate::args::ThreadArgs;
use crate::progress::Bar;
use crate::vtk::{write_series, Frame};

/// Run the scene described in a TOML file (see the `scene_file` docs and examples/scenes/).
#[derive(Debug, clap::Args)]
#[command(allow_hyphen_values = true)]
pub struct RunArgs {
    /// Scene file.
    scene: PathBuf,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    threads: ThreadArgs,
}

/// One recorded frame of the particles (for the VTK series).
struct FrameData {
    t: f64,
    x: Vec<f64>,
    y: Vec<f64>,
    radius: Vec<f64>,
    species: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    omega: Vec<f64>,
}

/// Largest memory the in-memory VTK frames of one run may take, bytes.
const MAX_FRAME_BYTES: u64 = 4_000_000_000;

/// The scene's world, as this command steps it.
type SceneWorld = World<Pc04Law>;

/// Runs the command.
pub fn run(a: RunArgs) -> Result<()> {
    a.threads.install()?;
    let text = std::fs::read_to_string(&a.scene)
        .with_context(|| format!("reading {}", a.scene.display()))?;
    let scene = SceneFile::from_toml(&text, &a.scene.display().to_string())?;
    let mut world = scene.build()?;
    print_warnings(&mut world);
    crate::output_paths::writable_dir(&a.out, "--out")?;
    if scene.output.vtk {
        // a link planted as vtk/ would take the frames elsewhere
        dem_scenarios::files::check_folder(&a.out.join("vtk"))?;
    }
    let steps = Steps::of(&scene, &world)?;
    let mut recorder = Recorder::new(scene.output.vtk);
    let mut bar = Bar::new(a.quiet);
    let start = Instant::now();
    recorder.record(&world);
    let status = step(&mut world, &scene, &steps, &mut recorder, &mut bar);
    bar.finish();
    print_warnings(&mut world);
    recorder.write(&a.out)?;
    if scene.output.snapshot && status.is_ok() {
        world.snapshot().save(&a.out.join("final.snap"))?;
    }
    let wall = start.elapsed().as_secs_f64();
    eprintln!(
        "{} steps, {:.3} s simulated, {:.1} s wall, {:.3e} particle-steps/s; outputs in {}",
        world.step_count(),
        world.time(),
        wall,
        world.step_count() as f64 * world.particles().len() as f64 / wall.max(1e-9),
        a.out.display()
    );
    status
}

/// Prints the world's pending warnings.
fn print_warnings(world: &mut SceneWorld) {
    for w in world.take_warnings() {
        eprintln!("warning: {w}");
    }
}

/// How the run is stepped: steps per frame, steps in all, and how often the stop flag is
/// polled.
struct Steps {
    per_frame: u64,
    total: u64,
    poll_every: u64,
}

impl Steps {
    /// The steps of `scene`, checked: a frame is at least a step, and the VTK frames held
    /// until the end fit in [`MAX_FRAME_BYTES`].
    fn of(scene: &SceneFile, world: &SceneWorld) -> Result<Self> {
        let dt = scene.dt_s;
        let per_frame =
            dem_scenarios::limits::step_count("output.every_s", scene.output.every_s, dt)?.max(1);
        let total = dem_scenarios::limits::step_count("duration_s", scene.duration_s, dt)?;
        if scene.output.every_s < dt {
            anyhow::bail!(
                "output.every_s = {} s is below dt_s = {dt} s: a frame cannot be written more often than a step",
                scene.output.every_s
            );
        }
        if scene.output.every_s > scene.duration_s {
            eprintln!(
                "warning: output.every_s = {} s exceeds duration_s = {} s: only the initial frame is written",
                scene.output.every_s, scene.duration_s
            );
        }
        // VTK frames are kept in memory until the end: size them before running
        let frames = total / per_frame + 1;
        let frame_bytes = 64 * world.particles().len() as u64;
        if scene.output.vtk && frames.saturating_mul(frame_bytes) > MAX_FRAME_BYTES {
            anyhow::bail!(
                "{frames} VTK frames of {} particles need {:.1} GB (cap {:.1} GB): raise output.every_s or set output.vtk = false",
                world.particles().len(),
                (frames.saturating_mul(frame_bytes)) as f64 / 1e9,
                MAX_FRAME_BYTES as f64 / 1e9
            );
        }
        // the stop flag is polled every simulated millisecond, whatever the frame interval
        let poll_every = ((1e-3 / dt).round() as u64).clamp(1, per_frame);
        Ok(Self {
            per_frame,
            total,
            poll_every,
        })
    }
}

/// The run's outputs as it goes: the energy table and, with VTK on, the frames.
struct Recorder {
    energy: String,
    frames: Vec<FrameData>,
    vtk: bool,
}

impl Recorder {
    fn new(vtk: bool) -> Self {
        Self {
            energy: String::from(
                "t_s,kinetic_energy_j,pair_contacts,wall_contacts,max_overlap_ratio\n",
            ),
            frames: Vec::new(),
            vtk,
        }
    }

    /// Records the world now: an energy line and (with VTK) a frame.
    fn record(&mut self, w: &SceneWorld) {
        let p = w.particles();
        let s = w.last_stats();
        let _ = writeln!(
            self.energy,
            "{:.6e},{:.9e},{},{},{:.4e}",
            w.time(),
            p.kinetic_energy(),
            s.kernel.pair_contacts,
            s.kernel.wall_contacts,
            s.kernel.max_overlap.ratio
        );
        if self.vtk {
            self.frames.push(FrameData {
                t: w.time(),
                x: p.x.clone(),
                y: p.y.clone(),
                radius: p.radius.clone(),
                species: p.species.iter().map(|&s| s as f64).collect(),
                vx: p.vx.clone(),
                vy: p.vy.clone(),
                omega: p.omega.clone(),
            });
        }
    }

    /// Writes `energy.csv` and (with VTK) `vtk/scene.pvd` with its frames into `out`.
    fn write(&self, out: &Path) -> Result<()> {
        let energy_path = out.join("energy.csv");
        dem_scenarios::files::write_atomic(&energy_path, self.energy.as_bytes())
            .with_context(|| format!("writing {}", energy_path.display()))?;
        if !self.vtk {
            return Ok(());
        }
        let vf: Vec<Frame<'_>> = self
            .frames
            .iter()
            .map(|f| Frame {
                time_s: f.t,
                x: &f.x,
                y: &f.y,
                scalars: vec![
                    ("radius_m", &f.radius),
                    ("species", &f.species),
                    ("vx_m_per_s", &f.vx),
                    ("vy_m_per_s", &f.vy),
                    ("omega_rad_per_s", &f.omega),
                ],
            })
            .collect();
        let vdir = out.join("vtk");
        dem_scenarios::files::create_folder(&vdir)?;
        write_series(&vdir, "scene", &vf)?;
        Ok(())
    }
}

/// Steps the whole duration, recording every frame and reporting progress; stops at an
/// engine error or a signal (the outputs so far are kept).
fn step(
    world: &mut SceneWorld,
    scene: &SceneFile,
    steps: &Steps,
    recorder: &mut Recorder,
    bar: &mut Bar,
) -> Result<()> {
    for s in 1..=steps.total {
        world.step()?;
        if s % steps.per_frame == 0 {
            recorder.record(world);
        }
        if s % steps.poll_every == 0 || s == steps.total {
            let n = world.particles().len().max(1) as f64;
            let info = ProgressInfo {
                phase: "run",
                done_s: world.time(),
                total_s: scene.duration_s,
                kinetic_energy_per_particle_j: world.particles().kinetic_energy() / n,
            };
            if bar.report(&info) == Control::Stop {
                anyhow::bail!("interrupted at t = {:.6} s", world.time());
            }
        }
    }
    Ok(())
}
