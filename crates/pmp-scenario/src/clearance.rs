//! Clearance over a recorded gesture: every body's shapes against the obstacles, against its
//! own other links and against the other bodies, sample by sample.
//!
//! It is measured with the shapes themselves (never the capsule proxies), whether or not the
//! scenario has the collision field: against the obstacles whenever there are any; against the
//! body's own links when it has a self-collision task; against the other bodies when there is
//! a body–body task (each of the last two also with `measure_clearance`). A scenario run without
//! its collision task then shows how it would collide, and a permanent near-contact of two links
//! (the Panda's links 5 and 7 are 3 mm apart over most of joint 6) does not hide the clearance a
//! scenario is about.

use std::sync::Arc;

use pmp_chain::{Data, FrameId, Model};
use pmp_collide::{BodyPairs, CollisionModel, ObstaclePairs, SelfPairs, World};
use pmp_field::{Side, State};
use pmp_synergy::Record;

use crate::Holding;

/// What one body is checked against.
struct Watched {
    obstacles: Option<ObstaclePairs>,
    own: Option<SelfPairs>,
}

/// The clearance checks of a scene.
pub struct Watch {
    models: Vec<Model>,
    names: Vec<String>,
    bodies: Vec<Watched>,
    pairs: Vec<(usize, usize, BodyPairs)>,
}

/// A body's body: its model, name, collision shapes (if any), start posture and the link pairs
/// its self-collision check leaves out besides the rigid, adjacent and touching ones.
pub struct WatchedBody<'a> {
    /// The body's name.
    pub name: &'a str,
    /// Its kinematic model (placed in the world).
    pub model: &'a Model,
    /// Its collision shapes; `None` (a built-in model) is not measured.
    pub collision: Option<&'a CollisionModel>,
    /// Its start posture (links touching there are left out of the self check).
    pub q0: &'a [f64],
    /// Link pairs allowed to touch.
    pub allowed: &'a [(String, String)],
    /// Whether to measure its links against each other.
    pub own: bool,
}

/// Where and when a body came closest.
#[derive(Debug, Clone, PartialEq)]
pub struct Closest {
    /// Signed clearance (m): negative when shapes penetrate.
    pub distance: f64,
    /// The body's link.
    pub link: String,
    /// The obstacle, the body's own other link, or `body/link` of another body.
    pub other: String,
    /// `obstacle`, `self` or `body`.
    pub kind: &'static str,
    /// When (s).
    pub t: f64,
}

/// A body's clearance over a gesture.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyClearance {
    /// The body's name.
    pub body: String,
    /// The smallest clearance per sample (`None` where nothing was measured).
    pub samples: Vec<Option<f64>>,
    /// The smallest over the gesture.
    pub min: Option<Closest>,
    /// Samples with clearance < 0.
    pub penetrations: usize,
    /// At the first sample, the closest pair of each kind (`obstacle`, `self`, `body`) measured.
    pub first: Vec<Closest>,
    /// At the last sample (the deadline), the closest pair of each kind: a barrier whose
    /// influence reaches past it still pushes at the end.
    pub last: Vec<Closest>,
}

impl Watch {
    /// Checks for `bodies` against `world`, with the pairs the collision fields watch (without
    /// their barrier). `pairs`: whether to measure every pair of bodies against each other.
    pub fn new(bodies: &[WatchedBody], world: Arc<World>, pairs: bool) -> Result<Self, pmp_collide::CollideError> {
        let mut watched = Vec::new();
        for b in bodies {
            let Some(collision) = b.collision else {
                watched.push(Watched { obstacles: None, own: None });
                continue;
            };
            let obstacles = (!world.obstacles().is_empty()).then(|| ObstaclePairs::new(collision, world.clone()));
            let allowed: Vec<(&str, &str)> = b.allowed.iter().map(|(x, y)| (x.as_str(), y.as_str())).collect();
            let own = match b.own {
                true => Some(SelfPairs::new(collision, b.model, b.q0)?.allow(&allowed)?),
                false => None,
            };
            watched.push(Watched { obstacles, own: own.filter(|f| !f.link_pairs().is_empty()) });
        }
        let measure_pairs = pairs;
        let mut pairs = Vec::new();
        for (i, a) in bodies.iter().enumerate().filter(|_| measure_pairs) {
            for (j, b) in bodies.iter().enumerate().skip(i + 1) {
                if let (Some(ca), Some(cb)) = (a.collision, b.collision) {
                    pairs.push((i, j, BodyPairs::new(ca, cb)));
                }
            }
        }
        Ok(Self {
            models: bodies.iter().map(|b| b.model.clone()).collect(),
            names: bodies.iter().map(|b| b.name.to_owned()).collect(),
            bodies: watched,
            pairs,
        })
    }

    /// Leaves out of the measure between bodies `a` and `b` the link pairs (of `a`, of `b`) in
    /// `allowed`, as their body–body field does.
    pub fn allow_between(
        &mut self,
        a: usize,
        b: usize,
        allowed: &[(&str, &str)],
    ) -> Result<(), pmp_collide::CollideError> {
        let flipped: Vec<(&str, &str)> = allowed.iter().map(|&(x, y)| (y, x)).collect();
        for (i, j, pairs) in &mut self.pairs {
            let these = match (*i, *j) {
                (i, j) if (i, j) == (a, b) => allowed,
                (i, j) if (i, j) == (b, a) => flipped.as_slice(),
                _ => continue,
            };
            *pairs = pairs.clone().allow(these)?;
        }
        Ok(())
    }

    /// The deepest overlap of a moving link with an obstacle at time `t`, each body at its
    /// posture in `q` (`None`: not checked): (body, link, obstacle, depth in m), or `None`. A barrier cannot push a
    /// link out of an obstacle it starts inside: its normal flips as the link moves, so the
    /// flow chatters in place (a pole through a Panda's base ran for minutes). Links that no
    /// joint moves cannot get out either way and are left out, and so are half-spaces: their
    /// contacts are cover balls, which enclose a shape and may dip below a surface it only
    /// touches.
    pub fn overlap(&self, t: f64, q: &[Option<&[f64]>]) -> Option<(String, String, String, f64)> {
        let mut deepest: Option<(String, String, String, f64)> = None;
        for (i, w) in self.bodies.iter().enumerate() {
            let (Some(pairs), Some(Some(qi))) = (&w.obstacles, q.get(i)) else { continue };
            let model = &self.models[i];
            let mut data = Data::new(model);
            if data.update(model, qi).is_err() {
                continue;
            }
            let state = State { model, data: &data, q: qi };
            let obstacles = pairs.world().obstacles();
            pairs.for_each_proximity(&state, t, 0.0, |p| {
                let solid = obstacles[p.obstacle].shape().as_halfspace().is_none();
                if p.distance < 0.0
                    && solid
                    && !model.variables_moving(p.frame).is_empty()
                    && deepest.as_ref().is_none_or(|d| -p.distance > d.3)
                {
                    let link = model.frame_name(p.frame).to_owned();
                    deepest = Some((self.names[i].clone(), link, obstacles[p.obstacle].name().to_owned(), -p.distance));
                }
            });
        }
        deepest
    }

    /// Every body's clearance at every sample of `record`; a tool's shape counts only while its
    /// body holds it (`holdings`, whose times `as_run` maps onto the record's).
    pub fn measure(
        &mut self,
        record: &Record,
        holdings: &[Holding],
        as_run: impl Fn(f64) -> f64,
    ) -> Vec<BodyClearance> {
        let held: Vec<(&Holding, f64, f64)> = holdings.iter().map(|h| (h, as_run(h.from), as_run(h.until))).collect();
        let mut out: Vec<BodyClearance> = self
            .names
            .iter()
            .map(|n| BodyClearance {
                body: n.clone(),
                samples: Vec::new(),
                min: None,
                penetrations: 0,
                first: Vec::new(),
                last: Vec::new(),
            })
            .collect();
        let mut data: Vec<Data> = self.models.iter().map(Data::new).collect();
        let n = record.samples.len();
        for (k, s) in record.samples.iter().enumerate() {
            for &(h, from, until) in &held {
                self.carry(h.body, h.frame, from <= s.t && s.t < until);
            }
            for ((d, m), b) in data.iter_mut().zip(&self.models).zip(&s.bodies) {
                d.update(m, &b.q).expect("recorded postures fit their models");
            }
            let found = self.closest_by_kind(&data, s);
            for (o, mut kinds) in out.iter_mut().zip(found) {
                let best = kinds.iter().min_by(|a, b| a.distance.total_cmp(&b.distance)).cloned();
                o.samples.push(best.as_ref().map(|c| c.distance));
                if let Some(c) = best {
                    o.penetrations += usize::from(c.distance < 0.0);
                    if o.min.as_ref().is_none_or(|m| c.distance < m.distance) {
                        o.min = Some(c);
                    }
                }
                kinds.sort_by(|a, b| a.distance.total_cmp(&b.distance));
                if k == 0 {
                    o.first.clone_from(&kinds);
                }
                if k + 1 == n {
                    o.last = kinds;
                }
            }
        }
        out
    }

    /// Every tool's shape counted as its body holds it at time `t` (as built).
    pub(crate) fn hold_at(&mut self, holdings: &[Holding], t: f64) {
        for h in holdings {
            self.carry(h.body, h.frame, h.holds(t));
        }
    }

    /// Takes up or puts down body `body`'s shapes on `frame`, in every check of it.
    fn carry(&mut self, body: usize, frame: FrameId, carried: bool) {
        let w = &mut self.bodies[body];
        if let Some(o) = &mut w.obstacles {
            o.carry(frame, carried);
        }
        if let Some(own) = &mut w.own {
            own.carry(frame, carried);
        }
        for (i, j, between) in &mut self.pairs {
            if *i == body {
                between.carry(Side::A, frame, carried);
            }
            if *j == body {
                between.carry(Side::B, frame, carried);
            }
        }
    }

    /// Per body, the closest pair of each kind at sample `s` (`data` updated to its postures).
    fn closest_by_kind(&self, data: &[Data], s: &pmp_synergy::Sample) -> Vec<Vec<Closest>> {
        let state = |i: usize| State { model: &self.models[i], data: &data[i], q: &s.bodies[i].q };
        let mut best: Vec<Vec<Closest>> = vec![Vec::new(); self.models.len()];
        let mut offer = |i: usize, c: Closest| match best[i].iter_mut().find(|b| b.kind == c.kind) {
            Some(b) if c.distance < b.distance => *b = c,
            Some(_) => {}
            None => best[i].push(c),
        };
        for (i, w) in self.bodies.iter().enumerate() {
            let found = w.obstacles.as_ref().and_then(|f| f.clearance(&state(i), s.t));
            if let Some(c) = found {
                offer(i, Closest { distance: c.distance, link: c.link, other: c.other, kind: "obstacle", t: s.t });
            }
            if let Some(c) = w.own.as_ref().and_then(|f| f.clearance(&state(i))) {
                offer(i, Closest { distance: c.distance, link: c.link, other: c.other, kind: "self", t: s.t });
            }
        }
        for (i, j, between) in &self.pairs {
            if let Some(c) = between.clearance(&state(*i), &state(*j)) {
                let (ni, nj) = (&self.names[*i], &self.names[*j]);
                let (d, t) = (c.distance, s.t);
                let other = format!("{nj}/{}", c.other);
                offer(*i, Closest { distance: d, link: c.link.clone(), other, kind: "body", t });
                let other = format!("{ni}/{}", c.link);
                offer(*j, Closest { distance: d, link: c.other, other, kind: "body", t });
            }
        }
        best
    }
}
