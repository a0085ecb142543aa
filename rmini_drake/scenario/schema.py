"""The scenario file schema (dataclasses, loaded with Drake's yaml_load_typed).

No `from __future__ import annotations` here: yaml_load_typed reads the real types.

Every field has a default, so a scenario names only what it changes. Poses are the
paper's form [qx, qy, qz, qw, x, y, z]; joint states are 6 values in rad.
"""


from dataclasses import dataclass, field

from rmini_drake import lcm_conventions
from rmini_drake.planning.world import DEFAULT_MARGIN_M


@dataclass
class TargetSpec:
    """A robot target: exactly one of `pose` (paper form) or `joints`."""

    pose: list[float] = field(default_factory=list)
    joints: list[float] = field(default_factory=list)


@dataclass
class StaticObstacleSpec:
    name: str = ""
    shape: str = "box"  # box | cylinder | sphere
    size: list[float] = field(default_factory=list)  # box [x, y, z]; cylinder [radius, length]; sphere [r]
    pose: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])


@dataclass
class HarmonicMotionSpec:
    """The paper's motion: centre + axis * amplitude * sin(2 pi f t + phase), t from appearance."""

    center: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.5])  # m, obstacle origin
    axis: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])  # direction (normalised)
    amplitude_m: float = 0.7
    frequency_hz: float = 0.6
    phase_rad: float = 0.0


@dataclass
class WaypointMotionSpec:
    """Piecewise-linear motion through `points` reached at `times_s` (from appearance)."""

    points: list[list[float]] = field(default_factory=list)  # [x, y, z] each
    times_s: list[float] = field(default_factory=list)  # strictly increasing, starting at 0
    loop: bool = True  # start over after the last point (jumping back to the first: make them equal)


@dataclass
class MovingObstacleSpec:
    """An obstacle that moves on its own; exactly one of `harmonic` or `waypoints`."""

    name: str = ""
    shape: str = "cylinder"
    size: list[float] = field(default_factory=lambda: [0.1, 1.0])
    appear_time_s: float = 0.0  # absent (from the scene and from planning) before this time
    harmonic: HarmonicMotionSpec | None = None
    waypoints: WaypointMotionSpec | None = None


@dataclass
class PlannerSpec:
    name: str = "RRTConnect"
    time_limit_s: float = 10.0
    seed: int = 0
    simplify: bool = True  # reduce vertices + partial shortcuts
    rope_shortcuts: bool = False  # also rope shortcuts: about half the path length, ~5 ms more
    range: float = 0.0  # rad; 0 keeps the planner's default
    # Clearance margin (m): planned configurations keep it from everything; edges are
    # certified collision-free by sampling at most 2 x margin of point motion apart.
    margin_m: float = DEFAULT_MARGIN_M


@dataclass
class PlanningModeSpec:
    """How the cycle-space planner plans and charges planning time.

    mode 'paper': each leg is planned on a snapshot of the obstacles taken when the leg
    starts and nothing is re-checked while it runs (the paper's Algorithm 3).
    mode 'predictive': obstacles are known only through the ObstacleSensor (`perception`);
    legs are planned in space and time against the estimator's prediction and the committed
    command is re-checked at `predictive.recheck_rate_hz` (rmini_drake/predictive).
    latency 'measured': a plan requested at sim time t takes effect at t + its measured
    wall time (planning + trajectory generation); 'fixed': at t + fixed_latency_s, for
    deterministic runs.
    """

    mode: str = "paper"
    latency: str = "fixed"
    fixed_latency_s: float = 0.05
    retry_delay_s: float = 0.1  # after a failed leg, hold this long before planning again


@dataclass
class PerceptionSpec:
    """What the obstacle sensor delivers (predictive mode): ObstacleSensor's settings.

    source 'synthetic': the diagram's ObstacleSensor samples the simulated obstacles;
    'lcm': an external tracker publishes them on `channel` (the hardware station's LCM;
    `rmini obstacle-tracker` stands in for one), and the planner holds while no message
    newer than `timeout_s` has arrived (before the first leg and once an obstacle was seen).
    """

    source: str = "synthetic"  # synthetic | lcm
    channel: str = lcm_conventions.OBSTACLES_CHANNEL  # with source 'lcm': where the tracker publishes
    timeout_s: float = 0.5  # with source 'lcm': tracker silence longer than this holds the planner
    rate_hz: float = 30.0  # obstacle pose measurements per second
    noise_std_m: float = 0.0  # Gaussian noise on each measured position, per axis
    latency_s: float = 0.0  # age of a measurement when it arrives
    dropout: float = 0.0  # fraction of measurements lost, in [0, 1)


@dataclass
class PredictiveSpec:
    """The predictive mode's knobs (defaults suit the r_mini cell; see rmini_drake/predictive)."""

    # The joint-space planner for its legs ("" = the scenario's planner.name): a leg is planned
    # on the spot, so the fastest one (RRTConnect) by default.
    planner: str = "RRTConnect"
    recheck_rate_hz: float = 50.0  # re-check of the committed command against the latest prediction
    hold_horizon_s: float = 1.0  # a parked arm must stay predicted-clear this long
    # A leg's target must stay predicted-clear for a whole period of any obstacle whose motion
    # is learnt periodic (at most 10 s): a pose inside its sweep is not parked at.
    park_through_period: bool = True
    # ... unless the next leg can leave that pose, clear, before the obstacle comes back: then
    # it is visited between the obstacle's passes.
    visit_between_passes: bool = True
    # ... or, when the next leg cannot (its own target in the sweep too), if the arm can go on
    # from the target, clear, to a refuge the motion does not reach within the period.
    exit_to_refuge: bool = True
    # After a failed leg search, an arm parked within 15 cm of where an obstacle that does not
    # repeat has been lately goes to wait at a refuge out of its sweep (README).
    wait_out_of_sweeps: bool = True
    max_wait_s: float = 3.0  # latest start delay a leg may choose
    accept_margin_m: float = 0.03  # new legs keep this beyond the predicted occupancy (hysteresis over react_margin_m)
    # ... growing from react_margin_m over this much arm motion from the leg's start and end
    # poses (an arm at a pose needs what parking there needs). 0 (accept_margin_m throughout):
    # 0.05 gave no more legs/min in 24 runs and a 0.6 mm near miss (README).
    accept_taper_m: float = 0.0
    react_margin_m: float = 0.005  # the committed command is replaced when it would come closer
    min_speed_bound_mps: float = 0.2  # floors of the learnt obstacle speed/acceleration bounds
    min_accel_bound_mps2: float = 0.2
    confidence: float = 3.0  # sigma multiplier of the prediction's radii
    max_obstacle_speed_mps: float = 3.0  # no obstacle is faster: bounds a velocity not yet measured
    learn_periodic: bool = True  # learn a periodic model when an obstacle's motion repeats
    # Retreats go at this fraction of the model's velocity limits (1: full). On the arm a retreat
    # at the full limits outruns the measured pose (joint lag + LCM/serial latency) by more than
    # the driver's 0.3 rad jump threshold, which then latches: scenarios/hardware_predictive.yaml uses 0.5.
    reaction_speed_scaling: float = 1.0
    # The arm farther than this behind the command [rad] (0: not checked): the planner holds where
    # it is (on the arm, after a diagram stall; below the driver's 0.3 rad jump threshold).
    max_tracking_error_rad: float = 0.0


@dataclass
class SimulationSpec:
    time_step_s: float = 0.004  # MultibodyPlant discrete step
    monitor_period_s: float = 0.01  # collision monitor rate
    planner_period_s: float = 0.01  # how often the cycle planner looks for a finished leg
    log_period_s: float = 0.02  # timeseries.csv sampling


@dataclass
class OutputSpec:
    directory: str = ""  # default results/<scenario name>
    replay: bool = True  # write replay.html (meshcat recording)
    replay_fps: float = 20.0


@dataclass
class HardwareSpec:
    """The physical arm, reached through `rmini driver` over LCM (`rmini run --hardware`)."""

    lcm_url: str = lcm_conventions.DEFAULT_LCM_URL
    command_channel: str = lcm_conventions.COMMAND_CHANNEL
    status_channel: str = lcm_conventions.STATUS_CHANNEL
    status_timeout_s: float = lcm_conventions.STATUS_TIMEOUT_S  # status older than this stops the run
    startup_timeout_s: float = lcm_conventions.STARTUP_TIMEOUT_S  # wait this long for the first status


@dataclass
class Scenario:
    name: str = ""
    description: str = ""
    robot_model: str = "r_mini.urdf"  # a packaged model, or a path (absolute or relative to the scenario file)
    initial: TargetSpec = field(default_factory=TargetSpec)
    goal: TargetSpec = field(default_factory=TargetSpec)
    intermediate: list[TargetSpec] = field(default_factory=list)  # optional poses between initial and goal
    static_obstacles: list[StaticObstacleSpec] = field(default_factory=list)
    moving_obstacles: list[MovingObstacleSpec] = field(default_factory=list)
    planner: PlannerSpec = field(default_factory=PlannerSpec)
    planning: PlanningModeSpec = field(default_factory=PlanningModeSpec)
    speed_scaling: float = 0.5  # fraction of the model's joint velocity (and acceleration) limits
    duration_s: float = 300.0
    stop_on_first_collision: bool = True
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    perception: PerceptionSpec = field(default_factory=PerceptionSpec)  # what the obstacle sensor delivers
    predictive: PredictiveSpec = field(default_factory=PredictiveSpec)  # planning.mode: predictive's knobs
    output: OutputSpec = field(default_factory=OutputSpec)
    hardware: HardwareSpec | None = None  # present: the scenario can run on the physical arm


@dataclass
class ExperimentRow:
    label: str = ""
    scenario: str = ""  # path, relative to the experiment file
    set: list[str] = field(default_factory=list)  # KEY=VALUE overrides, as `rmini run --set` takes them
    baseline: str = ""  # label of the row whose legs/min this row is compared with (e.g. obstacle-free)


@dataclass
class ExperimentSpec:
    """An experiment file: rows of scenarios, each run `iterations` times with seeds first_seed + k."""

    name: str = ""
    rows: list[ExperimentRow] = field(default_factory=list)
    iterations: int = 5
    first_seed: int = 1
    workers: int = 2
    duration_s: float = 0.0  # 0: each scenario's own duration
    replay: bool = False  # replay.html per run (large for 5-minute runs)
    # Start each iteration at a phase of the obstacles' oscillation drawn from its seed, as
    # a lab run starts whenever it starts; false keeps every scenario's own phase.
    random_obstacle_phase: bool = True
