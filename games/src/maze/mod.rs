//! The maze (000 §4): a perfect maze generated from a seed (every cell reachable, exactly one
//! path between any two cells), its walls as segments for the haptic world, the solution path for
//! optional guidance, and the score. Size (columns × rows) and corridor width set the difficulty.
//!
//! Geometry: cells are squares of side `corridor_width + wall_thickness`, column 0 row 0 at
//! `origin` (the lower-left corner, in the horizontal plane, m); the start is the lower-left cell,
//! the goal the upper-right one.

mod game;

pub use game::{MazeGame, MazeOutcome};

use crate::clock::{ConfigError, Side};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Maze configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MazeConfig {
    /// Columns (2–40). Default 6.
    pub columns: u32,
    /// Rows (2–40). Default 6.
    pub rows: u32,
    /// Free width of a corridor, m. Must leave room for the proxy: > 2 × `proxy_radius` + 2 mm.
    /// Default 0.03 m.
    pub corridor_width: f64,
    /// Wall thickness, m (0.001–0.05). Default 0.004 m.
    pub wall_thickness: f64,
    /// Radius of the proxy (the hand's god-object), m (0.002–0.03). Default 0.006 m.
    pub proxy_radius: f64,
    /// Seed.
    pub seed: u64,
    /// Lower-left corner, m.
    pub origin: [f64; 2],
    /// Wall stiffness rendered at the proxy, N/m (100–10000; the device limits it further).
    /// Default 2000 N/m.
    pub wall_stiffness: f64,
    /// Guidance along the solution path (assist-as-needed), N/m; 0 = none. Default 0. When the
    /// hand has stalled for `guidance_delay`, a spring of this stiffness pulls the proxy toward the
    /// next cell on the way to the goal (at most `guidance_max_force`), until the hand reaches it.
    pub guidance_stiffness: f64,
    /// Stall time before guidance engages, s (0.2–30). Default 1.5 s.
    pub guidance_delay: f64,
    /// Largest guidance force, N (0–10). Default 4 N.
    pub guidance_max_force: f64,
    /// Height of the maze's plane, m. Default 0.
    pub plane_height: f64,
    /// Virtual coupling stiffness between hand and proxy, N/m (100–5000). Default 1000 N/m.
    pub coupling_stiffness: f64,
    /// Virtual coupling damping, N·s/m (0–50). Default 10 N·s/m.
    pub coupling_damping: f64,
    /// Speed the time score expects along the solution, m/s (0.005–0.5). Default 0.04 m/s.
    pub reference_speed: f64,
    /// Time allowed, s (10–1800). Default 300 s.
    pub time_limit: f64,
    /// Which arm plays: the left arm plays the maze mirrored about x = 0 (its start on the
    /// right). Default right.
    pub side: Side,
    /// Haptic step, s. Default 0.001 s.
    pub dt: f64,
}

impl Default for MazeConfig {
    fn default() -> Self {
        Self {
            columns: 6,
            rows: 6,
            corridor_width: 0.03,
            wall_thickness: 0.004,
            proxy_radius: 0.006,
            seed: 1,
            origin: [-0.102, -0.102],
            wall_stiffness: 2000.0,
            guidance_stiffness: 0.0,
            guidance_delay: 1.5,
            guidance_max_force: 4.0,
            plane_height: 0.0,
            coupling_stiffness: 1000.0,
            coupling_damping: 10.0,
            reference_speed: 0.04,
            time_limit: 300.0,
            side: Side::Right,
            dt: 0.001,
        }
    }
}

impl MazeConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let range = |field, value, lo, hi| ConfigError::check_range("maze", field, value, lo, hi);
        range("columns", f64::from(self.columns), 2.0, 40.0)?;
        range("rows", f64::from(self.rows), 2.0, 40.0)?;
        range("wall_thickness", self.wall_thickness, 0.001, 0.05)?;
        range("proxy_radius", self.proxy_radius, 0.002, 0.03)?;
        range("corridor_width", self.corridor_width, 0.005, 0.2)?;
        range("wall_stiffness", self.wall_stiffness, 100.0, 10_000.0)?;
        range("guidance_stiffness", self.guidance_stiffness, 0.0, 2000.0)?;
        range("guidance_delay", self.guidance_delay, 0.2, 30.0)?;
        range("guidance_max_force", self.guidance_max_force, 0.0, 10.0)?;
        range("plane_height", self.plane_height, -1.0, 1.0)?;
        range("coupling_stiffness", self.coupling_stiffness, 100.0, 5000.0)?;
        range("coupling_damping", self.coupling_damping, 0.0, 50.0)?;
        range("reference_speed", self.reference_speed, 0.005, 0.5)?;
        range("time_limit", self.time_limit, 10.0, 1800.0)?;
        range("dt", self.dt, 1e-4, 0.01)?;
        for o in self.origin {
            range("origin", o, -1.0, 1.0)?;
        }
        let needed = 2.0 * self.proxy_radius + 0.002;
        if self.corridor_width <= needed {
            return Err(ConfigError {
                game: "maze",
                field: "corridor_width",
                value: self.corridor_width.to_string(),
                message: format!(
                    "narrower than the proxy (needs > {needed} m: 2 × proxy_radius + 2 mm)"
                ),
            });
        }
        Ok(())
    }

    /// Side of a cell, m.
    pub fn cell_size(&self) -> f64 {
        self.corridor_width + self.wall_thickness
    }
}

/// A wall segment (centre line) in the horizontal plane, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// One end.
    pub from: [f64; 2],
    /// The other end.
    pub to: [f64; 2],
}

const NORTH: u8 = 1;
const EAST: u8 = 2;
const SOUTH: u8 = 4;
const WEST: u8 = 8;

/// A generated maze.
#[derive(Debug, Clone, PartialEq)]
pub struct Maze {
    config: MazeConfig,
    /// Open sides per cell (bitmask of N, E, S, W), row-major.
    open: Vec<u8>,
    solution: Vec<(u32, u32)>,
    /// For every cell, the neighbouring cell one step closer to the goal (the goal maps to itself).
    toward_goal: Vec<usize>,
    /// For every cell, the number of steps to the goal.
    steps_to_goal: Vec<u32>,
}

impl Maze {
    /// Generates the maze (recursive backtracker from the seed) and solves it (breadth first).
    pub fn generate(config: MazeConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let (w, h) = (config.columns as usize, config.rows as usize);
        let mut open = vec![0_u8; w * h];
        let mut visited = vec![false; w * h];
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let mut stack = vec![(0_usize, 0_usize)];
        visited[0] = true;
        while let Some(&(c, r)) = stack.last() {
            let mut options = [(0, 0, 0_u8, 0_u8); 4];
            let mut n = 0;
            for (dc, dr, side, back) in [
                (0_i64, 1_i64, NORTH, SOUTH),
                (1, 0, EAST, WEST),
                (0, -1, SOUTH, NORTH),
                (-1, 0, WEST, EAST),
            ] {
                let (nc, nr) = (c as i64 + dc, r as i64 + dr);
                if nc >= 0
                    && nr >= 0
                    && (nc as usize) < w
                    && (nr as usize) < h
                    && !visited[nr as usize * w + nc as usize]
                {
                    options[n] = (nc as usize, nr as usize, side, back);
                    n += 1;
                }
            }
            if n == 0 {
                stack.pop();
                continue;
            }
            use rand::RngExt;
            let (nc, nr, side, back) = options[rng.random_range(0..n)];
            open[r * w + c] |= side;
            open[nr * w + nc] |= back;
            visited[nr * w + nc] = true;
            stack.push((nc, nr));
        }
        // Breadth-first search from the goal: every cell learns its neighbour toward the goal; the
        // solution is that chain from the start.
        let goal = w * h - 1;
        let mut previous = vec![usize::MAX; w * h];
        let mut queue = std::collections::VecDeque::from([goal]);
        previous[goal] = goal;
        while let Some(i) = queue.pop_front() {
            let (c, r) = (i % w, i / w);
            for (side, j) in [
                (NORTH, i + w),
                (EAST, i + 1),
                (SOUTH, i.wrapping_sub(w)),
                (WEST, i.wrapping_sub(1)),
            ] {
                let ok = match side {
                    NORTH => r + 1 < h,
                    EAST => c + 1 < w,
                    SOUTH => r > 0,
                    _ => c > 0,
                };
                if ok && open[i] & side != 0 && previous[j] == usize::MAX {
                    previous[j] = i;
                    queue.push_back(j);
                }
            }
        }
        let mut steps_to_goal = vec![0_u32; w * h];
        for start in 0..w * h {
            let (mut i, mut n) = (start, 0);
            while i != goal && n <= w * h {
                i = previous[i];
                n += 1;
            }
            steps_to_goal[start] = n as u32;
        }
        let mut solution = vec![(0, 0)];
        let mut i = 0;
        while i != goal {
            i = previous[i];
            solution.push(((i % w) as u32, (i / w) as u32));
        }
        Ok(Self {
            config,
            open,
            solution,
            toward_goal: previous,
            steps_to_goal,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MazeConfig {
        &self.config
    }

    /// Centre of a cell, m.
    pub fn cell_centre(&self, column: u32, row: u32) -> [f64; 2] {
        let s = self.config.cell_size();
        [
            self.config.origin[0] + (f64::from(column) + 0.5) * s,
            self.config.origin[1] + (f64::from(row) + 0.5) * s,
        ]
    }

    /// Whether the wall between two side-by-side cells is open.
    pub fn is_open(&self, column: u32, row: u32, side_north_east_south_west: usize) -> bool {
        let i = row as usize * self.config.columns as usize + column as usize;
        let bit = [NORTH, EAST, SOUTH, WEST]
            .get(side_north_east_south_west)
            .copied()
            .unwrap_or(0);
        self.open.get(i).is_some_and(|o| o & bit != 0)
    }

    /// The cell containing a point (clamped to the maze).
    pub fn cell_at(&self, point: [f64; 2]) -> (u32, u32) {
        let s = self.config.cell_size();
        let clamp = |v: f64, n: u32| {
            let i = ((v / s).floor()).max(0.0);
            (i as u32).min(n - 1)
        };
        (
            clamp(point[0] - self.config.origin[0], self.config.columns),
            clamp(point[1] - self.config.origin[1], self.config.rows),
        )
    }

    /// The neighbouring cell one step closer to the goal (the goal itself for the goal).
    pub fn next_toward_goal(&self, column: u32, row: u32) -> (u32, u32) {
        let w = self.config.columns as usize;
        let i = row as usize * w + column as usize;
        let j = self.toward_goal.get(i).copied().unwrap_or(i);
        ((j % w) as u32, (j / w) as u32)
    }

    /// Steps from a cell to the goal along the maze (0 at the goal).
    pub fn steps_to_goal(&self, column: u32, row: u32) -> u32 {
        let i = row as usize * self.config.columns as usize + column as usize;
        self.steps_to_goal.get(i).copied().unwrap_or(u32::MAX)
    }

    /// The start cell's and the goal cell's centres, m.
    pub fn start_and_goal(&self) -> ([f64; 2], [f64; 2]) {
        (
            self.cell_centre(0, 0),
            self.cell_centre(self.config.columns - 1, self.config.rows - 1),
        )
    }

    /// The cells from start to goal.
    pub fn solution(&self) -> &[(u32, u32)] {
        &self.solution
    }

    /// The solution as points (cell centres), m.
    pub fn solution_path(&self) -> Vec<[f64; 2]> {
        self.solution
            .iter()
            .map(|&(c, r)| self.cell_centre(c, r))
            .collect()
    }

    /// Every wall (outer boundary included) as centre-line segments, m.
    pub fn walls(&self) -> Vec<Wall> {
        let (w, h) = (self.config.columns, self.config.rows);
        let s = self.config.cell_size();
        let o = self.config.origin;
        let corner = |c: u32, r: u32| [o[0] + f64::from(c) * s, o[1] + f64::from(r) * s];
        let mut walls = vec![
            Wall {
                from: corner(0, 0),
                to: corner(w, 0),
            },
            Wall {
                from: corner(0, 0),
                to: corner(0, h),
            },
        ];
        for r in 0..h {
            for c in 0..w {
                if !self.is_open(c, r, 0) {
                    walls.push(Wall {
                        from: corner(c, r + 1),
                        to: corner(c + 1, r + 1),
                    });
                }
                if !self.is_open(c, r, 1) {
                    walls.push(Wall {
                        from: corner(c + 1, r),
                        to: corner(c + 1, r + 1),
                    });
                }
            }
        }
        walls
    }

    /// Length of the solution path through cell centres, m.
    pub fn solution_length(&self) -> f64 {
        self.solution_path()
            .windows(2)
            .map(|p| ((p[1][0] - p[0][0]).powi(2) + (p[1][1] - p[0][1]).powi(2)).sqrt())
            .sum()
    }
}

/// The maze score in [0, 1]: the mean of a time term, a contact term and a path term, each 1 when
/// perfect: `t_ref/max(t, t_ref)`, `1/(1 + contacts)`, and the path-length ratio
/// `solution_length/max(path_length, solution_length)`. `reference_time` is what the therapist
/// expects for this maze (s).
pub fn maze_score(
    time: f64,
    reference_time: f64,
    wall_contacts: u32,
    path_length: f64,
    solution_length: f64,
) -> f64 {
    let t = if time > 0.0 {
        (reference_time / time.max(reference_time)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = 1.0 / (1.0 + f64::from(wall_contacts));
    let p = if path_length > 0.0 {
        (solution_length / path_length.max(solution_length)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (t + c + p) / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_maze_every_cell_reachable_no_cycles() {
        for seed in 1..20 {
            let m = Maze::generate(MazeConfig {
                columns: 9,
                rows: 7,
                seed,
                ..MazeConfig::default()
            })
            .unwrap();
            // A spanning tree: passages = cells − 1 (each counted from both sides).
            let passages: u32 = m.open.iter().map(|o| o.count_ones()).sum::<u32>() / 2;
            assert_eq!(passages, 9 * 7 - 1, "seed {seed}");
            // The solution goes from start to goal through open, adjacent cells.
            let s = m.solution();
            assert_eq!((s[0], *s.last().unwrap()), ((0, 0), (8, 6)));
            for w in s.windows(2) {
                let (dc, dr) = (
                    i64::from(w[1].0) - i64::from(w[0].0),
                    i64::from(w[1].1) - i64::from(w[0].1),
                );
                assert_eq!(dc.abs() + dr.abs(), 1);
                let side = match (dc, dr) {
                    (0, 1) => 0,
                    (1, 0) => 1,
                    (0, -1) => 2,
                    _ => 3,
                };
                assert!(m.is_open(w[0].0, w[0].1, side));
            }
        }
    }

    #[test]
    fn same_seed_same_maze_and_walls_bound_it() {
        let a = Maze::generate(MazeConfig {
            seed: 4,
            ..MazeConfig::default()
        })
        .unwrap();
        let b = Maze::generate(MazeConfig {
            seed: 4,
            ..MazeConfig::default()
        })
        .unwrap();
        let c = Maze::generate(MazeConfig {
            seed: 5,
            ..MazeConfig::default()
        })
        .unwrap();
        assert_eq!(a, b);
        assert_ne!(a.open, c.open);
        // 6×6: 2 outer walls + (internal and the north/east boundary) = 2 + 2·36 − 35 passages.
        assert_eq!(a.walls().len(), 2 + 72 - 35);
        assert!(
            a.solution_length() >= 10.0 * a.config().cell_size() - 1e-12,
            "at least the Manhattan distance"
        );
    }

    #[test]
    fn bad_configuration_names_the_field() {
        let e = Maze::generate(MazeConfig {
            corridor_width: 0.01,
            ..MazeConfig::default()
        })
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("corridor_width = 0.01") && e.contains("narrower than the proxy"),
            "{e}"
        );
        let e = Maze::generate(MazeConfig {
            columns: 0,
            ..MazeConfig::default()
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("columns = 0"), "{e}");
    }

    #[test]
    fn every_cell_leads_to_the_goal() {
        let m = Maze::generate(MazeConfig {
            columns: 7,
            rows: 5,
            seed: 9,
            ..MazeConfig::default()
        })
        .unwrap();
        for r in 0..5 {
            for c in 0..7 {
                let mut cell = (c, r);
                for _ in 0..35 {
                    cell = m.next_toward_goal(cell.0, cell.1);
                }
                assert_eq!(cell, (6, 4), "from {c},{r}");
                let next = m.next_toward_goal(c, r);
                if (c, r) != (6, 4) {
                    assert_eq!(m.steps_to_goal(next.0, next.1) + 1, m.steps_to_goal(c, r));
                }
            }
        }
        assert_eq!(m.cell_at(m.cell_centre(3, 2)), (3, 2));
        assert_eq!(m.cell_at([-5.0, 5.0]), (0, 4));
    }

    #[test]
    fn score_terms() {
        assert!((maze_score(10.0, 10.0, 0, 1.0, 1.0) - 1.0).abs() < 1e-12);
        assert!(maze_score(20.0, 10.0, 3, 2.0, 1.0) < 0.6);
    }
}
