//! Per-contact observers: a hook called for every touching contact during force evaluation.
//!
//! The kernel is generic over the observer; [`NoObserver`] has `ENABLED = false`, so the
//! recording code is compiled out of the plain [`World::step`](crate::world::World::step).

use crate::law::ContactForce;

/// The other body of a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Body {
    /// A particle, by index in the store.
    Particle(u32),
    /// A wall, by index in the world's wall list.
    Wall(u32),
}

/// One touching contact as seen by an observer (forces on `i`; the other body gets the opposite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// Index of particle i.
    pub i: u32,
    /// The other body j.
    pub j: Body,
    /// Contact point (mid-point of the overlap on the line of centres), m.
    pub point: [f64; 2],
    /// Unit normal from j to i.
    pub normal: [f64; 2],
    /// Overlap δ, m.
    pub overlap: f64,
    /// Normal relative velocity v_n (negative while approaching), m/s.
    pub normal_velocity: f64,
    /// Slip velocity v_t along t̂ = ẑ × n̂, m/s.
    pub tangential_velocity: f64,
    /// The force on i (normal and tangential components), N.
    pub force: ContactForce,
}

impl ContactRecord {
    /// Force on i as a vector (x, y), N.
    pub fn force_on_i(&self) -> [f64; 2] {
        let [nx, ny] = self.normal;
        let ContactForce {
            normal, tangential, ..
        } = self.force;
        [normal * nx - tangential * ny, normal * ny + tangential * nx]
    }
}

/// Receives every touching contact of one force evaluation.
pub trait ContactObserver {
    /// When false, the kernel skips building records entirely.
    const ENABLED: bool = true;
    /// Called once per touching contact.
    fn contact(&mut self, record: &ContactRecord);
    /// `Some(k)`: only the contacts of particle index `k` are wanted. The step then runs on
    /// the fast, threaded path and only `k`'s contacts are evaluated for the observer (with
    /// the same arithmetic, so the records are those a full observation would give).
    fn only_particle(&self) -> Option<u32> {
        None
    }
}

/// Observes the contacts of one particle (by index) with a closure.
pub struct ParticleObserver<F> {
    /// Index of the observed particle.
    pub particle: u32,
    /// Called for each of its touching contacts.
    pub on_contact: F,
}

impl<F: FnMut(&ContactRecord)> ContactObserver for ParticleObserver<F> {
    fn contact(&mut self, record: &ContactRecord) {
        (self.on_contact)(record)
    }
    fn only_particle(&self) -> Option<u32> {
        Some(self.particle)
    }
}

/// The observer that observes nothing, at no cost.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl ContactObserver for NoObserver {
    const ENABLED: bool = false;
    #[inline(always)]
    fn contact(&mut self, _record: &ContactRecord) {}
}

impl<F: FnMut(&ContactRecord)> ContactObserver for F {
    #[inline]
    fn contact(&mut self, record: &ContactRecord) {
        self(record)
    }
}

/// Forwards the contacts of one particle (index) to `inner` (the step's adapter for
/// [`ContactObserver::only_particle`] under a law with history, which is observed on one
/// thread and filtered).
pub(crate) struct OnlyParticle<'a, O> {
    /// Index of the particle whose contacts pass.
    pub particle: u32,
    /// The observer they pass to.
    pub inner: &'a mut O,
}

impl<O: ContactObserver> ContactObserver for OnlyParticle<'_, O> {
    fn contact(&mut self, record: &ContactRecord) {
        if record.i == self.particle || record.j == Body::Particle(self.particle) {
            self.inner.contact(record);
        }
    }
}
