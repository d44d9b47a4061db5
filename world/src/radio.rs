//! The medium between the agents: whose radio reaches whom this tick, written into each
//! observation's [`Observation::radio`] (see [`swarm_protocol::radio`]).

use nalgebra::Point2;
use swarm_protocol::{Exchange, Observation, Radio, RobotId};

/// Marks in `observations[i]` the robots slot `i` hears. `position(i)` is slot `i`'s
/// position, `None` while its body is not in the arena (a waiting replacement).
///
/// `Global`: everyone hears everyone. `Local`: slots `i` and `j` hear each other when both
/// are in the arena within `range` of each other (a slot in the arena hears itself).
///
/// ```
/// use nalgebra::Point2;
/// use swarm_protocol::{Exchange, Observation};
/// use swarm_world::radio::mark_heard;
/// let at = [Some(Point2::new(0.0, 0.0)), Some(Point2::new(3.0, 0.0)), Some(Point2::new(9.0, 0.0))];
/// let mut obs: Vec<Observation> = (0..3).map(|i| Observation::empty(0, i)).collect();
/// mark_heard(Exchange::Local, 5.0, |i| at[i], &mut obs);
/// assert!(obs[0].radio.hears(1) && !obs[0].radio.hears(2) && obs[2].radio.count == 1);
/// mark_heard(Exchange::Global, 5.0, |i| at[i], &mut obs);
/// assert!(obs[0].radio.hears(2) && obs[2].radio.count == 3);
/// ```
pub fn mark_heard(
    exchange: Exchange,
    range: f64,
    position: impl Fn(usize) -> Option<Point2<f64>>,
    observations: &mut [Observation],
) {
    let n = observations.len();
    for obs in observations.iter_mut() {
        obs.radio = Radio::default();
    }
    match exchange {
        Exchange::Global => {
            let mut all = Radio { everyone: 1, ..Radio::default() };
            for j in 0..n {
                all.insert(j as RobotId);
            }
            for obs in &mut observations[..n] {
                obs.radio = all;
            }
        }
        Exchange::Local => {
            let r2 = range * range;
            for i in 0..n {
                let Some(pi) = position(i) else { continue };
                observations[i].radio.insert(i as RobotId);
                for j in i + 1..n {
                    let Some(pj) = position(j) else { continue };
                    if (pi - pj).norm_squared() <= r2 {
                        observations[i].radio.insert(j as RobotId);
                        observations[j].radio.insert(i as RobotId);
                    }
                }
            }
        }
    }
}
