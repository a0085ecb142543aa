# The predictive mode on the physical arm: the moving-obstacle scene of seed_dynamic_10 at the
# favoured 0.06 Hz reading (appearing at 8 s, after the first leg
# even on a loaded machine), planned in space and time against measurements of the cylinder.
# The cylinder is synthetic (simulated in the diagram) unless `perception.source: lcm`, when
# its measurements come from a tracker over LCM (README "Predictive mode on the arm"):
#   rmini emulate-arm --pty            # or a real arm
#   rmini driver --port /dev/pts/N
#   rmini obstacle-tracker scenarios/hardware_predictive.yaml   # only with perception.source: lcm
#   rmini run scenarios/hardware_predictive.yaml --hardware
name: hardware_predictive
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
moving_obstacles:
  - name: cylinder
    shape: cylinder
    size: [0.1, 1.0]
    appear_time_s: 8.0
    harmonic:
      center: [1.0, 0.0, 0.5]
      axis: [1.0, 0.0, 0.0]
      amplitude_m: 0.7
      frequency_hz: 0.06
      phase_rad: 0.0
planner:
  name: RRTConnect
  time_limit_s: 2.0
  seed: 0
planning:
  mode: predictive
  latency: measured
predictive:
  # The driver latches a command 0.3 rad from the measured pose: retreats at the model's full
  # velocity limits outrun the arm's measured pose (joint lag, LCM and serial latency) by more.
  reaction_speed_scaling: 0.5
  # A leg search that finds nothing tries every start delay up to max_wait_s: a shorter list
  # keeps the diagram's ticks short (a tick longer than the driver's 100 ms command expiry
  # stops the arm, and the catch-up after it can exceed the jump threshold).
  max_wait_s: 1.0
  # Still, a tick can outlast the expiry on a loaded machine: when the arm is this far behind
  # the command, hold where it is (the driver latches at 0.3 rad).
  max_tracking_error_rad: 0.2
perception:
  source: synthetic
  channel: RMINI_OBSTACLES
  rate_hz: 30.0
  timeout_s: 0.5
speed_scaling: 0.2
duration_s: 60.0
stop_on_first_collision: true
hardware:
  lcm_url: udpm://239.255.76.67:7667?ttl=0
  command_channel: RMINI_COMMAND
  status_channel: RMINI_STATUS
  status_timeout_s: 0.1
  startup_timeout_s: 5.0
