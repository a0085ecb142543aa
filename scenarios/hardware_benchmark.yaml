# The benchmark scene (§4.1) on the physical arm: the same diagram, the arm station swapped
# for the hardware station. Start `rmini driver --port /dev/ttyACM0` first (or, without an
# arm, `rmini emulate-arm --pty` and point the driver at the pty it prints), then:
#   rmini run scenarios/hardware_benchmark.yaml --hardware
# The run starts from the arm's measured pose; if that is not the initial pose, the first
# leg goes there.
name: hardware_benchmark
initial:
  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]
goal:
  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]
static_obstacles:
  - name: benchmark_box
    shape: box
    size: [0.5, 0.05, 0.575]
    pose: [0.0, 0.0, 0.0, 1.0, 0.45, 0.0, 0.2874]
planner:
  name: RRTConnect
  time_limit_s: 2.0
planning:
  mode: paper
  latency: measured
speed_scaling: 0.5
duration_s: 60.0
stop_on_first_collision: true
hardware:
  lcm_url: udpm://239.255.76.67:7667?ttl=0
  command_channel: RMINI_COMMAND
  status_channel: RMINI_STATUS
  status_timeout_s: 0.1
  startup_timeout_s: 5.0
