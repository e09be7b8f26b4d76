//! The order in which a sweep's threads take its runs.
//!
//! An angle's bisection is a chain of runs, each waiting for the one before, so
//! a chain that starts late leaves the other threads idle at the end. Here a
//! chain is ready as soon as its angle's grid row is known from the lowest speed
//! up to its first derailing cell (the bisection needs nothing above it), and a
//! free thread takes a ready chain before any grid cell. Grid cells go out
//! lowest speed first, angle by angle in turn, so chains become ready early and
//! the cells above the critical speeds are left to fill the threads at the end.
//!
//! Which thread runs what changes no result: each run depends only on its
//! (angle, speed), and the chain's speeds only on the grid row below the first
//! derailing cell.

use super::boundary::{self, BoundaryParams};
use super::store::{Kind, Run};
use super::{guarded, CellOutcome, Context, Plan};
use crate::error::{Error, Result};
use std::collections::VecDeque;
use std::sync::{Condvar, Mutex};

/// Every run of the grid rows and bisection chains of `angles`: per angle, the
/// grid row in speed order and the bisection runs in the order they ran.
pub(crate) fn run_all(
    plan: &Plan,
    ctx: &Context,
    angles: &[f64],
    threads: usize,
) -> Result<Vec<(Vec<CellOutcome>, Vec<Run>)>> {
    let ns = plan.speeds.len();
    let queue: Vec<(usize, usize)> = (0..ns)
        .flat_map(|i| (0..angles.len()).map(move |a| (a, i)))
        .collect();
    let state = Mutex::new(State {
        queue,
        next: 0,
        rows: vec![vec![None; ns]; angles.len()],
        chains: vec![Chain::Waiting; angles.len()],
        ready: VecDeque::new(),
        refine: vec![Vec::new(); angles.len()],
        in_flight: 0,
        error: None,
    });
    let wake = Condvar::new();
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| worker(plan, ctx, angles, &state, &wake));
        }
    });
    let s = state.into_inner().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = s.error {
        return Err(e);
    }
    Ok(s.rows
        .into_iter()
        .zip(s.refine)
        .map(|(row, refine)| {
            let row = row
                .into_iter()
                .map(|o| o.expect("every grid cell ran"))
                .collect();
            (row, refine)
        })
        .collect())
}

/// An angle's bisection chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Chain {
    /// Its row is not yet known up to the first derailing cell.
    Waiting,
    /// Queued in `ready`, or running.
    Started,
    /// Ran, or has nothing to run (no derailing cell, or the lowest speed derails).
    Done,
}

struct State {
    /// Grid cells (angle index, speed index) in the order they are handed out.
    queue: Vec<(usize, usize)>,
    next: usize,
    rows: Vec<Vec<Option<CellOutcome>>>,
    chains: Vec<Chain>,
    /// Angles whose chain is ready to run, oldest first.
    ready: VecDeque<usize>,
    refine: Vec<Vec<Run>>,
    /// Tasks taken and not yet finished.
    in_flight: usize,
    /// The first failure: no new task is handed out after it.
    error: Option<Error>,
}

enum Task {
    Cell(usize, usize),
    /// The chain of an angle, with its grid row up to the first derailing cell.
    Chain(usize, Vec<CellOutcome>),
}

/// A task's result.
enum Finished {
    Cell(usize, usize, CellOutcome),
    Chain(usize, Vec<Run>),
}

impl State {
    /// Mark angle `a`'s chain ready (or done) once its row is known up to the
    /// first derailing cell.
    fn update_chain(&mut self, a: usize) {
        if self.chains[a] != Chain::Waiting {
            return;
        }
        for (i, o) in self.rows[a].iter().enumerate() {
            match o {
                None => return,
                Some(o) if o.derailed => {
                    self.chains[a] = if i == 0 { Chain::Done } else { Chain::Started };
                    if i > 0 {
                        self.ready.push_back(a);
                    }
                    return;
                }
                Some(_) => {}
            }
        }
        self.chains[a] = Chain::Done;
    }

    fn take(&mut self) -> Option<Task> {
        if let Some(a) = self.ready.pop_front() {
            let prefix = self.rows[a]
                .iter()
                .map_while(|o| o.clone())
                .scan(false, |past, o| {
                    let keep = !*past;
                    *past |= o.derailed;
                    keep.then_some(o)
                })
                .collect();
            return Some(Task::Chain(a, prefix));
        }
        let &(a, i) = self.queue.get(self.next)?;
        self.next += 1;
        Some(Task::Cell(a, i))
    }
}

fn worker(plan: &Plan, ctx: &Context, angles: &[f64], state: &Mutex<State>, wake: &Condvar) {
    let lock = || state.lock().unwrap_or_else(|p| p.into_inner());
    loop {
        let task = {
            let mut s = lock();
            loop {
                if s.error.is_some() {
                    return;
                }
                if let Some(t) = s.take() {
                    s.in_flight += 1;
                    break t;
                }
                if s.in_flight == 0 {
                    return;
                }
                s = wake.wait(s).unwrap_or_else(|p| p.into_inner());
            }
        };
        // A panic in a task becomes its error: a worker must always report its
        // task finished, or the others would wait for it for ever.
        let done = match task {
            Task::Cell(a, i) => guarded(|| ctx.cell(plan, Kind::Grid, angles[a], plan.speeds[i]))
                .map(|o| Finished::Cell(a, i, o)),
            Task::Chain(a, prefix) => {
                guarded(|| run_chain(plan, ctx, angles[a], &prefix, &plan.params))
                    .map(|runs| Finished::Chain(a, runs))
            }
        };
        let mut s = lock();
        s.in_flight -= 1;
        match done {
            Ok(Finished::Cell(a, i, o)) => {
                s.rows[a][i] = Some(o);
                s.update_chain(a);
            }
            Ok(Finished::Chain(a, runs)) => {
                s.refine[a] = runs;
                s.chains[a] = Chain::Done;
            }
            Err(e) => {
                s.error.get_or_insert(e);
            }
        }
        wake.notify_all();
    }
}

/// The bisection runs of one angle from its grid row up to the first derailing
/// cell (the same runs `boundary::search` makes on the whole row).
fn run_chain(
    plan: &Plan,
    ctx: &Context,
    angle: f64,
    prefix: &[CellOutcome],
    params: &BoundaryParams,
) -> Result<Vec<Run>> {
    let mut runs = Vec::new();
    boundary::search(angle, &plan.speeds[..prefix.len()], prefix, params, |v| {
        let o = ctx.cell(plan, Kind::Refine, angle, v)?;
        runs.push(Run {
            angle_deg: angle,
            speed_kmh: v,
            outcome: o.clone(),
        });
        Ok(o)
    })?;
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::criteria::Mode;

    fn outcome(derailed: bool) -> CellOutcome {
        CellOutcome::for_tests(derailed, if derailed { Mode::Jumping } else { Mode::None })
    }

    fn state(angles: usize, speeds: usize) -> State {
        State {
            queue: (0..speeds)
                .flat_map(|i| (0..angles).map(move |a| (a, i)))
                .collect(),
            next: 0,
            rows: vec![vec![None; speeds]; angles],
            chains: vec![Chain::Waiting; angles],
            ready: VecDeque::new(),
            refine: vec![Vec::new(); angles],
            in_flight: 0,
            error: None,
        }
    }

    /// Contract: grid cells go out lowest speed first, angle by angle in turn;
    /// a chain is ready only once its row is known from the lowest speed up to
    /// the first derailing cell (a hole below it keeps it waiting), then it goes
    /// out before any grid cell with exactly that part of the row; a row whose
    /// lowest speed derails, or that never derails, has no chain.
    #[test]
    fn chains_start_once_their_row_is_known_to_the_first_derailment() {
        let mut s = state(3, 4);
        let order: Vec<(usize, usize)> = (0..4)
            .map(|_| match s.take() {
                Some(Task::Cell(a, i)) => (a, i),
                _ => panic!("a grid cell was due"),
            })
            .collect();
        assert_eq!(order, [(0, 0), (1, 0), (2, 0), (0, 1)]);
        // Angle 0: safe, (hole), derails — not ready until the hole is filled.
        s.rows[0][0] = Some(outcome(false));
        s.rows[0][2] = Some(outcome(true));
        s.update_chain(0);
        assert_eq!(s.chains[0], Chain::Waiting);
        s.rows[0][1] = Some(outcome(false));
        s.update_chain(0);
        assert_eq!(s.chains[0], Chain::Started);
        match s.take() {
            Some(Task::Chain(0, prefix)) => {
                assert_eq!(
                    prefix.iter().map(|o| o.derailed).collect::<Vec<_>>(),
                    [false, false, true]
                )
            }
            _ => panic!("the ready chain goes before grid cells"),
        }
        assert!(matches!(s.take(), Some(Task::Cell(1, 1))));
        // Angle 1: the lowest speed derails — nothing to bisect.
        s.rows[1][0] = Some(outcome(true));
        s.update_chain(1);
        assert_eq!(s.chains[1], Chain::Done);
        // Angle 2: never derails.
        for i in 0..4 {
            s.rows[2][i] = Some(outcome(false));
        }
        s.update_chain(2);
        assert_eq!(s.chains[2], Chain::Done);
        assert!(s.ready.is_empty());
    }
}
