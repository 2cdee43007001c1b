//! Every exercise type's parameters (see the module above) and its difficulty presets. Ranges are
//! those of each config's `validate` (held to them by a test); where a seed gives a value, the
//! config's own doc comment says which.

use super::ParameterGroup::{Advanced as A, Feel as F, Help as H, Safety as S, Task as T};
use super::Unit::{
    Centimetre as CM, CentimetrePerSecond as CMS, CentimetrePerSecondSquared as CMS2,
    Degree as DEG, Kilogram as KG, Millimetre as MM, Newton as N, NewtonPerMetre as NM,
    NewtonSecondPerMetre as NSM, None as NO, PerSecond as HZ, Percent as PCT, Second as SEC,
    Times as X,
};
use super::{Difficulty, Parameter, ParameterGroup, PresetValue, Unit};
use crate::game::GameKind;
use PresetValue::{Choice as C, Count as K, Number as V};

const fn p(
    path: &'static str,
    label: &'static str,
    help: &'static str,
    group: ParameterGroup,
    unit: Unit,
    range: Option<(f64, f64)>,
) -> Parameter {
    Parameter {
        path,
        label,
        help,
        unit,
        range,
        group,
        choices: &[],
    }
}

const fn choice(
    path: &'static str,
    label: &'static str,
    help: &'static str,
    group: ParameterGroup,
    choices: &'static [(&'static str, &'static str)],
) -> Parameter {
    Parameter {
        path,
        label,
        help,
        unit: NO,
        range: None,
        group,
        choices,
    }
}

const SIDES: &[(&str, &str)] = &[("right", "Right arm"), ("left", "Left arm")];
const DT: Parameter = p(
    "dt",
    "Time step",
    "The game's physics step (the haptic thread's period)",
    A,
    SEC,
    Some((1e-4, 0.01)),
);
const SEED: Parameter = p(
    "seed",
    "Random seed",
    "Makes a randomised layout or order repeatable",
    A,
    NO,
    None,
);

/// The arm of the table tasks (`arm.*`).
macro_rules! arm {
    () => {
        [
            choice("arm.side", "Arm", "Which arm plays; the left arm plays mirrored", T, SIDES),
            p("arm.upper_arm_length", "Upper arm length", "Shoulder to elbow (the patient's record gives it when known)", A, CM, Some((0.15, 0.45))),
            p("arm.forearm_length", "Forearm length", "Elbow to the centre of the hand", A, CM, Some((0.15, 0.5))),
            p("arm.shoulder", "Shoulder position", "The shoulder in device coordinates, right arm (x mirrored for the left)", A, CM, Some((-1.0, 1.0))),
        ]
    };
}

/// The law of the therapy exercises (`impedance.*`).
macro_rules! impedance {
    ($stiffness:literal) => {
        [
            p("impedance.mass", "Felt mass", "The mass the handle feels like along the movement", F, KG, Some((0.1, 20.0))),
            p("impedance.stiffness", $stiffness, "The spring along the movement", F, NM, Some((0.0, 50_000.0))),
            p("impedance.cross_stiffness", "Hold on the line", "The spring that keeps the hand on the line", F, NM, Some((0.0, 50_000.0))),
            p("impedance.damping_ratio", "Damping ratio", "Damping of the felt impedance (1: critically damped)", A, NO, Some((0.1, 3.0))),
            p("impedance.coupling_stiffness", "Coupling stiffness", "How stiffly the device tracks the law (within the device's limit)", A, NM, Some((100.0, 6_000.0))),
            p("impedance.coupling_damping", "Coupling damping", "Damping of the device's tracking", A, NSM, Some((0.0, 100.0))),
        ]
    };
}

const CLOCK: &[Parameter] = &[
    choice("layout", "Layout", "Targets on the table, or in front of the patient in 3D", T, &[("planar", "Flat: 8 targets on the table"), ("spatial", "Upright: 4 targets in front (3D)")]),
    p("reach", "Reach", "How far the targets are from the centre", T, CM, Some((0.02, 0.4))),
    p("scale", "Workspace scale", "Scales the reach to the patient's arm", T, X, Some((0.3, 2.0))),
    p("rounds", "Rounds", "Times round all the targets", T, NO, Some((1.0, 100.0))),
    choice("order", "Target order", "Clockwise, or shuffled each round", T, &[("in_order", "Clockwise"), ("randomised", "Shuffled")]),
    SEED,
    p("target_tolerance", "Target size", "How near the target counts as reached", T, CM, Some((0.002, 0.05))),
    p("dwell", "Hold on target", "Time to stay on a target", T, SEC, Some((0.0, 2.0))),
    p("timeout_factor", "Time allowed per reach", "In movement times; then the next target", T, X, Some((1.0, 10.0))),
    choice("side", "Arm", "Which arm plays; the left arm plays mirrored", T, SIDES),
    p("centre", "Clock centre", "Centre of the clock in device coordinates", A, CM, Some((-1.0, 1.0))),
    choice("adaptation", "Adapt the help", "How the robot's help follows the patient's performance", H, &[("levels", "In three levels (004)"), ("continuous", "Continuously (004)"), ("off", "Keep the starting help")]),
    p("initial_stiffness", "Starting assistance", "The robot's pull towards the target at the start", H, NM, Some((0.0, 2000.0))),
    p("initial_movement_time", "Starting movement time", "Time the robot's help allows a reach at the start", H, SEC, Some((1.0, 20.0))),
    p("assistance_damping", "Assistance damping", "Damping of the robot's pull", A, NSM, Some((0.0, 100.0))),
    p("out_of_plane_stiffness", "Hold in the plane", "How firmly the hand is held in the game's plane", F, NM, Some((0.0, 10_000.0))),
    DT,
];

const CIRCLE: &[Parameter] = &[
    p("radius", "Circle size", "Radius of the circle to draw", T, CM, Some((0.02, 0.3))),
    p("repetitions", "Repetitions", "Circles to draw", T, NO, Some((1.0, 50.0))),
    p("centre", "Circle centre", "Centre in device coordinates", A, CM, Some((-1.0, 1.0))),
    choice("side", "Arm", "Which arm draws", T, SIDES),
    p("repetition_timeout", "Time per circle", "Time allowed for one circle", T, SEC, Some((1.0, 120.0))),
    DT,
];

const MAZE: &[Parameter] = &[
    p("columns", "Columns", "Cells across", T, NO, Some((2.0, 40.0))),
    p("rows", "Rows", "Cells deep", T, NO, Some((2.0, 40.0))),
    p("corridor_width", "Corridor width", "Free width of a corridor", T, CM, Some((0.005, 0.2))),
    p("wall_thickness", "Wall thickness", "Thickness of the maze's walls", A, MM, Some((0.001, 0.05))),
    p("proxy_radius", "Hand radius", "Radius of the hand's point in the maze", A, MM, Some((0.002, 0.03))),
    SEED,
    p("origin", "Maze corner", "Lower-left corner in device coordinates", A, CM, Some((-1.0, 1.0))),
    p("wall_stiffness", "Wall stiffness", "How hard the walls feel (the device limits it further)", F, NM, Some((100.0, 10_000.0))),
    p("guidance_stiffness", "Guidance", "The robot's pull along the way out when the hand stalls (0: none)", H, NM, Some((0.0, 2000.0))),
    p("guidance_delay", "Guidance after", "Time stalled before the guidance starts", H, SEC, Some((0.2, 30.0))),
    p("guidance_max_force", "Largest guidance force", "The most the guidance pulls", S, N, Some((0.0, 10.0))),
    p("plane_height", "Plane height", "Height of the maze's plane", A, CM, Some((-1.0, 1.0))),
    p("coupling_stiffness", "Coupling stiffness", "Spring between the hand and its point in the maze", A, NM, Some((100.0, 5000.0))),
    p("coupling_damping", "Coupling damping", "Damping of that spring", A, NSM, Some((0.0, 50.0))),
    p("reference_speed", "Expected speed", "The speed the time score expects along the way out", T, CMS, Some((0.005, 0.5))),
    p("time_limit", "Time allowed", "The game ends after this long", T, SEC, Some((10.0, 1800.0))),
    choice("side", "Arm", "Which arm plays; the left arm plays the maze mirrored", T, SIDES),
    DT,
];

const DRINKING: &[Parameter] = &{
    let arm = arm!();
    [
        arm[0], arm[1], arm[2], arm[3],
        p("table_height", "Table height", "Height of the table top", T, CM, Some((-0.5, 0.2))),
        p("glass_place", "Glass place", "Where the glass stands (x, y), right arm", T, CM, Some((-1.0, 1.0))),
        p("glass_radius", "Glass radius", "Radius of the glass", T, CM, Some((0.02, 0.05))),
        p("glass_height", "Glass height", "Height of the glass", T, CM, Some((0.05, 0.2))),
        p("glass_mass", "Glass weight", "Mass of the empty glass (the water's is added)", F, KG, Some((0.01, 1.0))),
        p("fill", "Fill level", "How full the glass is", T, PCT, Some((0.1, 0.98))),
        p("slosh_damping_ratio", "Water damping", "How quickly the water settles", A, NO, Some((0.005, 1.0))),
        p("spill_rate", "Spill rate", "How fast water above the rim leaves", A, HZ, Some((0.1, 100.0))),
        choice("grasp_mode", "Grasp by", "Hold still at the glass, or press a button", T, &[("dwell", "Holding still"), ("button", "A button")]),
        p("grasp_dwell", "Hold still for", "Time to hold still to grasp or release", T, SEC, Some((0.1, 5.0))),
        p("grasp_tolerance", "Grasp distance", "How near the glass the hand must be", T, CM, Some((0.005, 0.05))),
        p("drink_time", "Drinking time", "Time to hold the glass at the mouth", T, SEC, Some((0.5, 20.0))),
        p("mouth_tolerance", "Mouth distance", "How near the mouth the glass must be", T, CM, Some((0.01, 0.08))),
        p("place_tolerance", "Put-down distance", "How near its place the glass goes back", T, CM, Some((0.01, 0.1))),
        p("rest", "Rest position", "Where the hand rests on the table (x, y), right arm", T, CM, Some((-1.0, 1.0))),
        p("rest_tolerance", "Rest distance", "How near the rest the hand comes back", T, CM, Some((0.01, 0.08))),
        p("phase_timeout", "Time per phase", "Time allowed for each phase", T, SEC, Some((5.0, 300.0))),
        p("reference_time", "Expected time", "What the time score expects for the whole task", T, SEC, Some((5.0, 300.0))),
        p("proxy_radius", "Hand radius", "Radius of the hand's point", A, CM, Some((0.005, 0.03))),
        p("coupling_stiffness", "Coupling stiffness", "Spring between the hand and its point", A, NM, Some((100.0, 5000.0))),
        p("coupling_damping", "Coupling damping", "Damping of that spring", A, NSM, Some((0.0, 50.0))),
        p("surface_stiffness", "Table and glass stiffness", "How hard the table and the glass feel", F, NM, Some((100.0, 10_000.0))),
        DT,
    ]
};

const WIPING: &[Parameter] = &{
    let arm = arm!();
    [
        arm[0], arm[1], arm[2], arm[3],
        p("table_height", "Table height", "Height of the table top", T, CM, Some((-0.5, 0.2))),
        p("area_centre", "Area centre", "Centre of the dirty area (x, y), right arm", T, CM, Some((-1.0, 1.0))),
        p("area_size", "Area size", "Size of the dirty area (x, y)", T, CM, Some((0.05, 0.5))),
        p("patches", "Patches", "Patches across and deep", T, NO, Some((1.0, 10.0))),
        p("force_band", "Pressing force", "Least and most pressing force that cleans", S, N, Some((0.5, 14.0))),
        p("wipe_length", "Wiping per patch", "Sponge travel a patch needs to be clean", T, CM, Some((0.02, 2.0))),
        p("sponge_radius", "Sponge size", "Radius of the sponge", T, CM, Some((0.01, 0.04))),
        p("time_limit", "Time allowed", "The task ends after this long", T, SEC, Some((10.0, 600.0))),
        p("reference_time", "Expected time", "What the time score expects", T, SEC, Some((5.0, 600.0))),
        p("coupling_stiffness", "Coupling stiffness", "Spring between the hand and the sponge", A, NM, Some((100.0, 5000.0))),
        p("coupling_damping", "Coupling damping", "Damping of that spring", A, NSM, Some((0.0, 50.0))),
        p("table_stiffness", "Table stiffness", "How hard the table feels", F, NM, Some((100.0, 10_000.0))),
        DT,
    ]
};

const DIRECTION: Parameter = p(
    "direction",
    "Direction",
    "The direction of the movement (x right, y forward, z up)",
    T,
    NO,
    None,
);

const ISOMETRIC: &[Parameter] = &{
    let law = impedance!("Handle stiffness");
    [
        DIRECTION,
        p("target_force", "Target force", "The push to reach", T, N, Some((0.5, 100.0))),
        p("hold_fraction", "Counts from", "Holding counts from this share of the target", T, PCT, Some((0.3, 1.0))),
        p("hold_time", "Hold time", "Time to hold each contraction", T, SEC, Some((1.0, 60.0))),
        p("rest_time", "Rest", "Rest between contractions", T, SEC, Some((0.0, 300.0))),
        p("contraction_timeout", "Time per contraction", "Then the contraction counts as not held", T, SEC, Some((2.0, 300.0))),
        p("repetitions", "Contractions", "How many", T, NO, Some((1.0, 50.0))),
        law[0], law[1], law[2], law[3], law[4], law[5],
        DT,
    ]
};

const ISOKINETIC: &[Parameter] = &{
    let law = impedance!("Line stiffness");
    [
        DIRECTION,
        p("distance", "Stroke length", "Length of a stroke", T, CM, Some((0.02, 0.4))),
        p("speed", "Speed", "The constant speed of the handle", T, CMS, Some((0.005, 0.3))),
        p("force_threshold", "Push to move", "The handle moves while the push exceeds this", F, N, Some((0.2, 50.0))),
        p("repetitions", "Repetitions", "Each out and back", T, NO, Some((1.0, 50.0))),
        choice("both_directions", "Both directions active", "The patient pulls back too (otherwise the robot returns the handle)", T, &[]),
        p("rest_time", "Rest", "Rest after each repetition", T, SEC, Some((0.0, 300.0))),
        p("stroke_timeout", "Time per stroke", "Time allowed for one stroke", T, SEC, Some((2.0, 600.0))),
        law[0], law[1], law[2], law[3], law[4], law[5],
        DT,
    ]
};

const ISOTONIC: &[Parameter] = &{
    let law = impedance!("Line stiffness");
    [
        DIRECTION,
        p("distance", "Stroke length", "Length of a stroke", T, CM, Some((0.02, 0.4))),
        p("load", "Load", "The constant force against the outward movement", F, N, Some((0.5, 50.0))),
        p("repetitions", "Repetitions", "Each out and back", T, NO, Some((1.0, 50.0))),
        p("repetition_timeout", "Time per repetition", "Time allowed for one repetition", T, SEC, Some((2.0, 600.0))),
        law[0], law[1], law[2], law[3], law[4], law[5],
        DT,
    ]
};

const PATH_MODES: &[(&str, &str)] = &[
    ("passive", "Passive: the robot moves the arm"),
    ("active_assisted", "Active-assisted: the robot helps"),
    ("active", "Active: the patient moves alone"),
];

const PATH: &[Parameter] = &{
    let law = impedance!("Passive stiffness");
    [
        p("name", "Path name", "Shown to the therapist", T, NO, None),
        p("via_points", "Via points", "The path, from the rest position outward (taught or typed)", A, CM, None),
        p("speed", "Speed", "Speed along the path", T, CMS, Some((0.005, 0.06))),
        p("max_acceleration", "Acceleration limit", "The most the movement accelerates", S, CMS2, Some((0.01, 2.0))),
        p("repetitions", "Repetitions", "Per series, each out and back", T, NO, Some((1.0, 50.0))),
        p("series", "Series", "How many series", T, NO, Some((1.0, 10.0))),
        p("rest_time", "Pause", "At the rest position between repetitions", T, SEC, Some((0.0, 60.0))),
        p("break_time", "Break", "Between series", T, SEC, Some((0.0, 600.0))),
        p("range_increase", "Range increase", "Each series' path grows by this share", T, PCT, Some((0.0, 0.5))),
        choice("first_repetition", "First repetition", "Mode of each series' first repetition", H, PATH_MODES),
        choice("mode", "Later repetitions", "Mode of the other repetitions", H, PATH_MODES),
        p("assist_stiffness", "Assistance", "The robot's pull in active-assisted repetitions", H, NM, Some((0.0, 5_000.0))),
        p("tracking_tolerance", "Tracking tolerance", "A repetition straying farther is reported", S, CM, Some((0.001, 0.1))),
        law[0], law[1], law[2], law[3], law[4], law[5],
        DT,
    ]
};

const DIAGNOSTICS: &[Parameter] = &{
    let law = impedance!("Handle stiffness");
    [
        p("range_time", "Range of motion time", "Time to explore the range of motion", T, SEC, Some((5.0, 120.0))),
        p("directions", "Push directions", "Directions of the maximum-force pushes (unit vectors, 1–6)", T, NO, None),
        p("push_time", "Push time", "Time to push in each direction", T, SEC, Some((2.0, 20.0))),
        p("rest_time", "Rest", "Rest between pushes", T, SEC, Some((0.0, 60.0))),
        law[0], law[1], law[2], law[3], law[4], law[5],
        DT,
    ]
};

const BLOCK: &[Parameter] = &[
    p("block_mass", "Block weight", "Mass of the block", F, KG, Some((0.2, 8.0))),
    p("friction", "Friction", "Friction between the block and the floor", F, NO, Some((0.0, 1.5))),
    p("block_half_size", "Block size", "Half the block's edge", T, CM, Some((0.01, 0.08))),
    p("start", "Start position", "Where the foot plate starts on the axis", T, CM, Some((-0.2, 0.2))),
    p("gap", "Gap to the block", "Between the foot's start and the block", T, CM, Some((0.005, 0.1))),
    p("distance", "Push distance", "How far the block is pushed to the mark", T, CM, Some((0.02, 0.25))),
    p("tolerance", "Mark tolerance", "How near the mark the block must rest", T, CM, Some((0.002, 0.05))),
    p("repetitions", "Repetitions", "Pushes", T, NO, Some((1.0, 50.0))),
    p("repetition_timeout", "Time per push", "Time allowed per repetition", T, SEC, Some((5.0, 120.0))),
    p("block_stiffness", "Block face stiffness", "0: the block is felt through its weight and friction alone", F, NM, Some((0.0, 10_000.0))),
    p("proxy_radius", "Foot radius", "Radius of the foot's point", A, MM, Some((0.002, 0.03))),
    p("coupling_stiffness", "Coupling stiffness", "Spring between the foot and its point", A, NM, Some((100.0, 10_000.0))),
    p("coupling_damping", "Coupling damping", "Damping of that spring", A, NSM, Some((0.0, 500.0))),
    DT,
];

const BRICKS: &[Parameter] = &[
    p("field_half_width", "Field width", "The paddle moves within ± this", T, CM, Some((0.03, 0.25))),
    p("centre", "Field centre", "Centre of the field on the axis", A, CM, Some((-0.2, 0.2))),
    p("paddle_half_width", "Paddle size", "Half the paddle's width", T, CM, Some((0.01, 0.08))),
    p("field_height", "Field height", "Height of the field above the paddle", T, CM, Some((0.1, 0.6))),
    p("rows", "Rows of bricks", "How many rows", T, NO, Some((1.0, 6.0))),
    p("columns", "Bricks per row", "How many per row", T, NO, Some((1.0, 10.0))),
    p("ball_speed", "Ball speed", "How fast the ball moves", T, CMS, Some((0.03, 0.5))),
    p("ball_radius", "Ball size", "Radius of the ball", T, CM, Some((0.004, 0.03))),
    p("misses_allowed", "Misses allowed", "Then the game ends", T, NO, Some((1.0, 20.0))),
    p("time_limit", "Time allowed", "The game ends after this long", T, SEC, Some((10.0, 900.0))),
    p("wall_stiffness", "Wall stiffness", "How hard the side walls feel", F, NM, Some((100.0, 10_000.0))),
    p("proxy_radius", "Paddle radius", "Radius of the paddle's point", A, MM, Some((0.002, 0.03))),
    p("coupling_stiffness", "Coupling stiffness", "Spring between the foot and the paddle", A, NM, Some((100.0, 10_000.0))),
    p("coupling_damping", "Coupling damping", "Damping of that spring", A, NSM, Some((0.0, 500.0))),
    DT,
];

const GATES: &[Parameter] = &[
    p("axis", "Steering joint", "0 pronation/supination, 1 abduction/adduction, 2 flexion/extension", T, NO, Some((0.0, 2.0))),
    p("amplitude", "Range", "The gates lie within ± this of the centre", T, DEG, Some((0.05, 1.2))),
    p("centre", "Neutral angle", "The joint's neutral angle", T, DEG, Some((-0.5, 0.5))),
    p("gate_half_width", "Gate opening", "Half a gate's opening", T, DEG, Some((0.02, 0.4))),
    p("gates", "Gates", "How many", T, NO, Some((1.0, 100.0))),
    p("interval", "Time between gates", "Seconds from one gate to the next", T, SEC, Some((1.0, 20.0))),
    p("lead_time", "Time before the first", "Seconds before the first gate arrives", T, SEC, Some((1.0, 20.0))),
    DT,
];

const TEACH: &[Parameter] = &[
    p("max_points", "Most via points", "The most points a taught path may have", T, NO, Some((2.0, 50.0))),
    p("min_spacing", "Least spacing", "A point closer than this to the previous one is refused", T, CM, Some((0.001, 0.1))),
    DT,
];

/// Every parameter of `kind`'s exercises (none for a plan: it holds other exercises).
pub fn parameters(kind: GameKind) -> &'static [Parameter] {
    match kind {
        GameKind::Clock => CLOCK,
        GameKind::Circle => CIRCLE,
        GameKind::Maze => MAZE,
        GameKind::Drinking => DRINKING,
        GameKind::Wiping => WIPING,
        GameKind::Isometric => ISOMETRIC,
        GameKind::Isokinetic => ISOKINETIC,
        GameKind::Isotonic => ISOTONIC,
        GameKind::Path => PATH,
        GameKind::Teach => TEACH,
        GameKind::Plan => &[],
        GameKind::Diagnostics => DIAGNOSTICS,
        GameKind::Block => BLOCK,
        GameKind::Bricks => BRICKS,
        GameKind::Gates => GATES,
    }
}

/// What `level` sets of `kind`'s parameters (paths and values, SI); empty for a kind without
/// presets (teaching, a plan, the diagnostics: an assessment is the same for everyone).
pub fn difficulty(kind: GameKind, level: Difficulty) -> &'static [(&'static str, PresetValue)] {
    use Difficulty::{Easy, Hard, Medium};
    match (kind, level) {
        // 004's level 1–3 assistance (K, t) and reach.
        (GameKind::Clock, Easy) => &[("reach", V(0.10)), ("target_tolerance", V(0.02)), ("initial_stiffness", V(600.0)), ("initial_movement_time", V(10.0)), ("rounds", K(1))],
        (GameKind::Clock, Medium) => &[("reach", V(0.14)), ("target_tolerance", V(0.01)), ("initial_stiffness", V(300.0)), ("initial_movement_time", V(7.5)), ("rounds", K(2))],
        (GameKind::Clock, Hard) => &[("reach", V(0.18)), ("target_tolerance", V(0.006)), ("initial_stiffness", V(100.0)), ("initial_movement_time", V(5.0)), ("rounds", K(3))],
        (GameKind::Circle, Easy) => &[("radius", V(0.05)), ("repetitions", K(3)), ("repetition_timeout", V(60.0))],
        (GameKind::Circle, Medium) => &[("radius", V(0.075)), ("repetitions", K(5)), ("repetition_timeout", V(30.0))],
        (GameKind::Circle, Hard) => &[("radius", V(0.10)), ("repetitions", K(8)), ("repetition_timeout", V(20.0))],
        (GameKind::Maze, Easy) => &[("columns", K(4)), ("rows", K(4)), ("corridor_width", V(0.04)), ("guidance_stiffness", V(300.0)), ("time_limit", V(600.0))],
        (GameKind::Maze, Medium) => &[("columns", K(6)), ("rows", K(6)), ("corridor_width", V(0.03)), ("guidance_stiffness", V(100.0)), ("time_limit", V(300.0))],
        (GameKind::Maze, Hard) => &[("columns", K(9)), ("rows", K(9)), ("corridor_width", V(0.02)), ("guidance_stiffness", V(0.0)), ("time_limit", V(240.0))],
        (GameKind::Drinking, Easy) => &[("fill", V(0.4)), ("grasp_tolerance", V(0.04)), ("mouth_tolerance", V(0.06)), ("phase_timeout", V(90.0))],
        (GameKind::Drinking, Medium) => &[("fill", V(0.7)), ("grasp_tolerance", V(0.02)), ("mouth_tolerance", V(0.03)), ("phase_timeout", V(40.0))],
        (GameKind::Drinking, Hard) => &[("fill", V(0.9)), ("grasp_tolerance", V(0.012)), ("mouth_tolerance", V(0.02)), ("phase_timeout", V(25.0))],
        (GameKind::Wiping, Easy) => &[("sponge_radius", V(0.03)), ("wipe_length", V(0.1)), ("time_limit", V(240.0))],
        (GameKind::Wiping, Medium) => &[("sponge_radius", V(0.02)), ("wipe_length", V(0.2)), ("time_limit", V(120.0))],
        (GameKind::Wiping, Hard) => &[("sponge_radius", V(0.015)), ("wipe_length", V(0.35)), ("time_limit", V(90.0))],
        (GameKind::Isometric, Easy) => &[("target_force", V(3.0)), ("hold_time", V(3.0)), ("repetitions", K(3))],
        (GameKind::Isometric, Medium) => &[("target_force", V(5.0)), ("hold_time", V(5.0)), ("repetitions", K(5))],
        (GameKind::Isometric, Hard) => &[("target_force", V(10.0)), ("hold_time", V(8.0)), ("repetitions", K(8))],
        (GameKind::Isokinetic, Easy) => &[("speed", V(0.03)), ("force_threshold", V(1.0)), ("repetitions", K(3))],
        (GameKind::Isokinetic, Medium) => &[("speed", V(0.05)), ("force_threshold", V(2.0)), ("repetitions", K(5))],
        (GameKind::Isokinetic, Hard) => &[("speed", V(0.08)), ("force_threshold", V(5.0)), ("repetitions", K(8))],
        (GameKind::Isotonic, Easy) => &[("load", V(2.0)), ("repetitions", K(5))],
        (GameKind::Isotonic, Medium) => &[("load", V(5.0)), ("repetitions", K(8))],
        (GameKind::Isotonic, Hard) => &[("load", V(10.0)), ("repetitions", K(12))],
        (GameKind::Path, Easy) => &[("speed", V(0.02)), ("mode", C("passive")), ("repetitions", K(3))],
        (GameKind::Path, Medium) => &[("speed", V(0.03)), ("mode", C("active_assisted")), ("repetitions", K(3))],
        (GameKind::Path, Hard) => &[("speed", V(0.05)), ("mode", C("active")), ("repetitions", K(5))],
        (GameKind::Block, Easy) => &[("block_mass", V(1.0)), ("friction", V(0.2)), ("distance", V(0.06)), ("tolerance", V(0.02))],
        (GameKind::Block, Medium) => &[("block_mass", V(2.0)), ("friction", V(0.4)), ("distance", V(0.10)), ("tolerance", V(0.01))],
        (GameKind::Block, Hard) => &[("block_mass", V(4.0)), ("friction", V(0.6)), ("distance", V(0.15)), ("tolerance", V(0.006))],
        (GameKind::Bricks, Easy) => &[("ball_speed", V(0.06)), ("paddle_half_width", V(0.04)), ("misses_allowed", K(10))],
        (GameKind::Bricks, Medium) => &[("ball_speed", V(0.10)), ("paddle_half_width", V(0.025)), ("misses_allowed", K(5))],
        (GameKind::Bricks, Hard) => &[("ball_speed", V(0.16)), ("paddle_half_width", V(0.015)), ("misses_allowed", K(3))],
        (GameKind::Gates, Easy) => &[("gate_half_width", V(0.15)), ("interval", V(7.0)), ("amplitude", V(0.2))],
        (GameKind::Gates, Medium) => &[("gate_half_width", V(0.1)), ("interval", V(5.0)), ("amplitude", V(0.25))],
        (GameKind::Gates, Hard) => &[("gate_half_width", V(0.06)), ("interval", V(3.0)), ("amplitude", V(0.35))],
        (GameKind::Teach | GameKind::Plan | GameKind::Diagnostics, _) => &[],
    }
}
