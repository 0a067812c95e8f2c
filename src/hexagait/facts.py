"""The named model facts: every number that decides a result and is not a setting of a run.

A run's settings live in its configuration (``TrainConfig``, ``SimConfig``,
``PlannerConfig``, the ``Scenario``), which ``config.toml`` records. What is
left is here, in one place, each with why it has its value: what the
project's words mean in numbers (a straight walk, success, a sliding foot,
standing), the ground's heightfield, the robot's moves, footholds and contact
sites, the landing reflex, the documented ranges of the physics a robot may
meet, and the studies' own figures. Numerical tolerances (a polygon's least
area, a bisection's steps) stay beside the code they bound. A change to any of them
changes results, and hexagait's release and commit (``[versions]`` in a
run's ``config.toml``) say which values a run was made with.
"""

from __future__ import annotations

from dataclasses import dataclass

# What a straight walk is

GRAVITY_M_S2 = 9.81
"""Standard gravity: MuJoCo's default, which the scene keeps."""

STRAIGHT_DRIFT_DEG = 5.0
"""A straight walk drifts at most this in heading..."""

STRAIGHT_OVER_TRANSITIONS = 120
"""...over this many transitions (a planner's candidates and an evaluation walk this long:
48 s at the paper's 0.4 s a transition)."""

STRAIGHT_TURN_DEG = STRAIGHT_DRIFT_DEG / STRAIGHT_OVER_TRANSITIONS
"""Mean turn a transition that a straight walk allows."""

STRAIGHT_RADIUS_M = 5.0
"""Turning radius from which a walk counts as straight: a crawl that goes nowhere
turns a tight circle, however few degrees it turns."""

MIN_TRANSPORT_M = 0.01
"""Distance under which a walk has no cost of transport (it went nowhere)."""

# What success is under drawn physics

SUCCESS_SPEED_RATIO = 0.8
"""A gait walked under drawn physics succeeds where it keeps this share of its nominal
walk's speed..."""

SUCCESS_DRIFT_DEG = 10.0
"""...and ends within this of its heading."""

# What a sliding foot is

SLIP_THRESHOLD_M = 0.020
"""A foot slips in a transition when it moves more than this along the ground while loaded.

Measured (``Measurements.foot_slip_m``): a planted foot of the scripted gaits
moves at most 8 mm a transition (tripod and wave; 11 mm in the tetrapod), the
sphere foot rolling and the contacts giving a little; a foot dragged on the
ground while the others hold (FBFBFB -> FFFBFB drags L2) moves 31 to 32 mm.
20 mm lies between the two with room on both sides.
"""

# What standing is

STAND_MAX_TILT_DEG = 2.0
"""A held pose stands when the body tilts less than this..."""

STAND_MAX_SAG_M = 0.005
"""...and its centre is within this of the nominal body height."""

# The ground: the terrains' heightfield and levels

LEGGED_GYM_BASE_HEIGHT_M = 0.5
"""ANYmal C's nominal base height in legged_gym (``base_height_target``): the scale's unit."""

CELL_M = 0.01
"""Heightfield cell: the foot's radius, so that a stone or a gap edge is resolved."""

X_RANGE_M = (-0.8, 3.2)
"""The heightfield's extent along +x: behind the start, and past the 2 m goal."""

HALF_WIDTH_M = 1.0
"""The heightfield's half extent along y."""

PLATFORM_HALF_M = 0.35
"""Half side of the flat start platform at height 0 (the robot's feet reach 0.26 m)."""

PIT_DEPTH_M = 0.2
"""Depth of a gap or of the pit between stones: deeper than any leg reaches."""

LEVELS = (0.2, 0.4, 0.6, 0.8, 1.0)
"""The difficulties the terrain table walks (level 0 of a kind is nearly flat)."""

SUCCESS_DISTANCE_M = 2.0
"""A walk over a terrain succeeds when the body's centre gets this far along +x ..."""

SUCCESS_TRANSITIONS = 120
"""... within this many transitions, without a fall: 0.56 of the tripod's flat speed."""

# What stopped a walk over the ground

STALL_TRANSITIONS = 30
"""A walk over the ground stalls where, over its last this many transitions..."""

STALL_M = 0.05
"""...it gains less than this along +x."""

GAP_FOOT_DEPTH_M = 0.06
"""A foot this far below the start is in a gap (obstacles and rough ground reach 0.04 m)."""

# The robot's moves and footholds

DEFAULT_WAYPOINTS = 16
"""Waypoints per leg move, both ends included."""

ARC_WAYPOINTS = 32
"""Waypoints of a swing arc's move: twice the line's, since the arc turns joints faster
near its ends."""

FOOTHOLD_SHARES = (0.0, 0.25, -0.25, 0.45, -0.45)
"""Where a landing foot may be placed, as shares of the stroke along it from its state's
foothold, in order of preference: the paper's (0), then nearer to it first, farther ahead
before behind. Within the reach of every leg of the default robot (about +-0.58 of its
stroke); kept under half a stroke so that a foot placed nearer stays on its side of the
neutral point and is sensed in the state it was commanded to."""

HOME_STATE = 455
"""State of the ``home`` keyframe: FBFBFB, standing, the tripod gait's first state."""

DEFAULT_WEAK_FRACTION = 0.2
"""A weak leg's servo strength, as a share of nominal, where ``LEG:weak`` gives none."""

FOOT_SAMPLE_OFFSETS = ((0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0))
"""Where the ground is read under a landing foot, in foot radii from its centre: the
centre and four points on its rim (``hexagait.sim.ground``)."""

# The landing reflex

REFLEX_S = 0.01
"""How soon the reflex answers a touch, or its absence: the rollouts of a move's second
half (where a landing foot comes down) and of the settle last about this long."""

BUMP_M = 0.01
"""A landing foot's touch is a bump (where it stops) when it is this much higher than the
plane of the standing feet: the foot's radius; lower touches are ordinary ground."""

LOWER_M_S = 0.4
"""How fast a foot still in the air lowers after its move (the AX-12A's no-load speed
turns the femur about 1 m/s at the foot)."""

# Imprinting a plan

IMPRINT_MARGIN = 1.0
"""How far an imprinted action's value is set above its state's best (``QAgent.imprint``)."""

# The gait library

HELD_TRANSITIONS = 120
"""Transitions a library gait walks held on its heading by the path follower (a translation:
the figure of the gait under closed-loop steering)."""

# Adapting when a leg fails

ADAPT_BELIEF: dict[str, tuple[float, float]] = {
    "friction": (0.4, 1.5),
    "mass": (0.7, 1.3),
    "strength": (0.7, 1.3),
    "latency_s": (0.0, 0.04),
}
"""The physics a damaged robot believes it may have, each factor uniform in its range
(friction, mass and strength as shares of nominal; latency in seconds): wide enough for
real servos and floors, from a polished floor to rubber on carpet, a payload or none, a
sagging supply, and a pose engine's frame of delay."""

DIAGNOSIS_TRANSITIONS = 12
"""Transitions of the healthy gait the diagnosis watches."""

SPEED_WINDOW = 40
"""Transitions over which the walking speed is measured."""

ENTERING_CYCLES = 1
"""Cycles of a new plan that its check leaves out: the robot enters the cycle from
wherever it stood (R3 missing under seed 0's physics walks its first cycle at a third of
its speed)."""

REVISE_BELOW = 0.5
"""A plan walking less than this share of the speed the robot expects of it drops the
belief behind it."""

MAX_REVISIONS = 3
"""Beliefs the robot may drop; and, apart, times it may plan again for the physics its
walk identifies anew."""

STOP_WITHIN = 0.9
"""A plan whose last two cycles walked at least this share of the speed the robot expects
of it (under the physics it identified) ends the adaptation: the robot walks on."""

IDENTIFY_DRAWS = 32
"""Physics drawn from the belief that the identification weighs, beside nominal physics."""

IDENTIFY_SEED = 1000
"""The first of those draws' seeds (the study's robots use seeds from 0)."""

IDENTIFY_MISMATCH_M = 0.002
"""What a sensed state a replay misses costs in the identification, in metres of forward
progress (a transition advances about 0.01 m on a broken robot): the sensed states decide
between physics that progress alike."""

IDENTIFY_CONTENDERS = 4
"""Fault hypotheses, within one sensed state of the best, whose physics are identified to
choose among them."""

IDENTIFY_KEPT = 3
"""The best-matching physics each candidate plan is walked under: the plan must hold on
the few physics the record cannot tell apart."""

HOLD_DEADBAND_DEG = 2.0
"""Error of its mean heading over a stride that a walking robot lets be before it turns
its footholds to hold its heading: every turn of the footholds shortens the stride along
the heading."""

HOLD_TURN_PER_DEG = 0.1
"""Turn share a degree of yaw error beyond the deadband asks of a walking robot: twice the
path follower's, since a broken robot's gait turns by itself, and the error at which the
hold cancels that turn is the turn over this gain."""

HOLD_MAX_TURN = 0.5
"""The most turn share the hold asks: a broken robot's fastest cycles turn up to a third
of a degree a transition."""

# The model's contact sites and ground

TOUCH_SITE_SCALE = 1.5
"""A foot's touch site radius as a share of the foot's: it holds the contact points."""

BELLY_SITE_MARGIN_M = 0.005
"""The belly's touch site is the torso box grown by this."""

FLOOR_BELOW_TERRAIN_M = 0.01
"""The plane under a heightfield lies this far below its lowest cells."""

PLATFORM_RECESS_M = 0.01
"""The heightfield under the start platform lies this far below its top."""

REST_DROP_M = 0.0005
"""A reset pose starts this far above the floor, then settles."""

# The robot's files (export and replay)

EXPORT_WALK_TRANSITIONS = 120
"""Transitions the greedy policy walks from s0 to find the cycle an export plays."""

SATURATED_SHARE = 0.99
"""An actuator force this close to its limit (a share of it) is at stall."""

# The robot's files: the pose header

POSE_ENGINE_RATE_HZ = 30.0
"""The Bioloid pose engine's interpolation rate: the header's poses are no denser."""

# The physics a robot may meet


@dataclass(frozen=True)
class PhysicsRange:
    """Where a physics factor may be set (``bounds``) and the realistic span it is drawn from."""

    low: float
    high: float
    bounds: tuple[float, float]
    source: str


PHYSICS_RANGES: dict[str, PhysicsRange] = {
    "friction": PhysicsRange(
        0.5,
        1.25,
        (0.05, 3.0),
        "foot-floor friction scale; legged_gym's default friction_range is 0.5..1.25",
    ),
    "mass": PhysicsRange(
        0.9,
        1.3,
        (0.5, 3.0),
        "body mass scale: -10 % (no battery) to +30 % (a Raspberry Pi, a camera and a "
        "2,200 mAh 3S LiPo on the plate, about 0.3 kg)",
    ),
    "strength": PhysicsRange(
        0.75,
        1.0,
        (0.05, 1.5),
        "servo torque scale: the AX-12A's stall torque is rated at 12 V and scales with "
        "the supply, 9 to 12 V (ROBOTIS e-manual)",
    ),
    "latency_s": PhysicsRange(
        0.0,
        0.04,
        (0.0, 0.1),
        "command delay: up to one 30 Hz pose-engine frame plus bus and USB delays "
        "(the Dynamixel return delay defaults to 0.5 ms); at most the settle time",
    ),
    "sensor_noise_n": PhysicsRange(
        0.0,
        0.3,
        (0.0, 5.0),
        "standard deviation of the foot touch reading: an FSR's noise and drift at "
        "light load, below the 0.5 N contact threshold",
    ),
}
"""Each physics factor's documented range (drawn by domain randomisation) and hard bounds."""

SENSING_RANGES: dict[str, PhysicsRange] = {
    "height_noise_m": PhysicsRange(
        0.0,
        0.005,
        (0.0, 0.05),
        "standard deviation of a ground height measured at a foothold (a depth camera's "
        "at under a metre); set per scenario, not drawn by domain randomisation",
    ),
}
"""Noise of the ground map a robot senses its footholds on: a factor of the world, like
the physics, but not drawn, so that domain randomisation draws what it drew before."""
