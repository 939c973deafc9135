# dartcatch run configuration: every key at its default.
#
#   dartcatch run --config deploy/dartcatch.yaml
#
# Every key may be left out (it then keeps the default shown here), so a real file only needs
# what differs. Keys, ranges and meanings: docs/configuration.md. A test loads this file and
# checks that it equals the built-in defaults, so it cannot drift from them.

cameras: sim              # camera backend: "sim", "aravis" (GigE/USB3 Vision cameras) or "aravis-fake"
setpoints: sim-robot      # setpoint sink: sim-robot (in-process simulated robot) | can (section can:)
duration_s: 0             # stop after this many seconds; 0 = run until SIGINT/SIGTERM
status_interval_s: 1      # period of the live status line, seconds

# The simulated cell: scene, throws and the simulated cameras' faults.
sim:
  seed: 1                         # the scene is deterministic by seed
  fps: 100                        # trigger rate, frames per second (1..2000)
  throws: 0                       # 0 = as many as fit the run's duration
  gap_between_throws_s: 1         # from one throw's impact to the next release
  wobble_max_deg: 5               # largest wobble amplitude of the dart's axis
  speed_min: 5                    # m/s
  speed_max: 9                    # m/s
  noise_sigma: 2                  # sensor noise, grey levels
  distractors: 0                  # dart-coloured blobs in each camera's background
  drop_probability: 0             # per frame: the frame never arrives
  incomplete_probability: 0       # per frame: the frame arrives with packets missing
  late_probability: 0             # per frame: the frame arrives late_ns late
  late_ns: 20000000
  trigger_jitter_ns: 20000        # sigma of the trigger time jitter
  exposure_ns: 1000000
  link_bits_per_s: 1e9            # camera link bandwidth: sets when a frame is complete
  trigger_log: ""                 # replay this trigger log's times instead of the trigger clock
  sensor_thread:                  # each simulated camera's "hardware": it also publishes frames
    priority: 85                  # above capture (80): nothing on the host delays a frame
    cpus: []

# Aravis cameras (cameras: aravis or aravis-fake; docs/cameras.md). aravis-fake starts two
# simulated GigE cameras on 127.0.0.1 and 127.0.0.2 in a private network namespace (their
# addresses, not camera0/camera1) serving the simulated scene.
aravis:
  camera0: "127.0.0.1"            # device id, serial number or IP address (`dartcatch cameras`)
  camera1: "127.0.0.2"
  pixel_format: "BayerRG8"        # BayerRG8, BayerGR8, BayerGB8 or BayerBG8
  exposure_us: 1000               # ExposureTime (or ExposureTimeAbs), microseconds
  gain: 0                         # Gain (or GainRaw), in the camera's units
  packet_size: 8000               # GevSCPSPacketSize, bytes; 0 = leave as the camera has it
  frame_rate: 0                   # AcquisitionFrameRate; 0 = leave (triggered cameras)
  trigger_source: "Line0"         # Line0, Line1, ... or Software (the driver fires at sim.fps)
  trigger_activation: "RisingEdge"  # "" = leave as the camera has it
  clock: "own"                    # "own" (offset learnt) or "host_realtime" (PTP-synchronised cameras)
  socket_buffer_bytes: 4194304    # receive socket buffer (capped by net.core.rmem_max)
  frame_retention_ms: 30          # an unfinished frame is closed (incomplete) after this
  reconnect_interval_ms: 500      # a lost camera is reopened this often
  stream_thread:                  # Aravis's receive thread: fills the pool slots, publishes frames
    priority: 86                  # above the sensor threads' 85
    cpus: []

# The simulated robot that moves the board toward the setpoints.
robot:
  max_accel_g: 6                  # acceleration limit in g (the paper's 6 g)
  max_speed_mps: 3
  reach_m: 0.3                    # the board centre stays within this radius of home
  bull_radius_m: 0.0159           # a dart within this of the board centre is a catch
  return_after_ms: 200            # go home this long after the predicted impact
  thread:
    priority: 0                   # 0 = normal scheduler; 1..99 = SCHED_FIFO
    cpus: []                      # [] = any CPU

# The CAN bus, for setpoints: can (docs/can-protocol.md, deploy/dartcatch.dbc). The robot
# simulator on the other end (dartcatch robot-sim) reads the same section.
can:
  interface: can0                 # SocketCAN interface (can0, vcan0, ...)
  fd: false                       # true: setpoints as 16-byte CAN FD frames (interface MTU 72)
  setpoint_id: 0x120              # 11-bit identifiers, hex or decimal
  heartbeat_id: 0x121
  robot_status_id: 0x140
  sim_clock_id: 0x1F0             # sent only with cameras: sim (the robot simulator's scene clock)
  heartbeat_hz: 10
  robot_status_hz: 50             # robot-sim's status rate
  robot_timeout_ms: 500           # no robot status this long: heartbeat fault "robot silent"
  reopen_ms: 1000                 # retry a missing or vanished interface this often
  resend_ms: 1                    # retry a setpoint the full TX queue refused this often
  send_buffer_bytes: 0            # SO_SNDBUF; 0 = the kernel's default
  thread:                         # the sink's service thread dc-can (heartbeat, receive, stamps)
    priority: 0
    cpus: []

# The trigger line's source (docs/trigger.md): its events are drained into the log the pipeline
# matches frames against, by the thread dc-trigger every 0.5 ms.
trigger:
  thread:
    priority: 60
    cpus: []
  source: "sim"                   # sim | gpio | usb (gpio/usb: a hardware source pulses cameras: aravis at sim.fps)
  pulse_width_us: 100             # the hardware source's pulse width
  gpio:                           # trigger.source gpio (libgpiod): dartcatch trigger list shows chips and lines
    chip: ""                      # gpiochip0, /dev/gpiochip0 or the chip's label
    output_line: ""               # name or offset of the line wired to every camera's trigger input
    input_line: ""                # "" or an input wired to the output: the kernel's edge timestamps
    priority: 0                   # SCHED_FIFO priority of the pulse thread dc-gpio-trig
  usb:                            # trigger.source usb: the USB trigger controller (docs/trigger-usb-protocol.md)
    vid_pid: "1209:0001"
    serial: ""                    # "" : the only one present
    ping_rate_hz: 10              # clock-sync exchanges per second

# Detector workers: which implementation, how many threads, where, and the colour thresholds.
detector:
  implementation: best            # best|reference|scalar|avx2|avx512 (all find the same candidates)
  workers: 2                      # 1..16
  priority: 75
  wake_ahead_ms: 0.15             # poll from this long before the next frame is due; 0 = sleep
  cpus: []                        # for every worker without a list of its own
  # worker0_cpus: [2]             # per worker (worker0_cpus .. worker15_cpus); [] = use cpus
  # worker1_cpus: [3]
  hue_min_deg: 198                # hue window, degrees, exclusive
  hue_max_deg: 234
  value_min: 102                  # value window in 1/510 units, exclusive
  value_max: 357
  chroma_min: 40                  # 0..510
  min_neighbours: 7               # of the 3x3 filter's 9 pixels
  min_pixels: 6                   # filtered pixels a candidate needs
  leaf_size: 16                   # candidate search stops at rectangles this small
  max_candidates: 4               # per image
  position: blob_centroid         # blob_centroid | tie_centroid (the paper's rule)
  base_sigma_px: 0.1              # added to every candidate's position sigma

# The tracker thread: stereo pairing of candidates and the multi-trajectory Kalman tracker.
tracker:
  priority: 70
  cpus: []
  model: per-camera-swing         # per-camera-swing | per-camera (Approach 2) | viewline-midpoint (Approach 1) | per-camera-com
  max_gap_m: 0.02                 # viewlines further apart saw different things
  volume_min: [-1.5, -1.5, 0.02]  # working volume (m); triangulations outside are not darts
  volume_max: [1.5, 2, 3.5]
  accel_noise_q: 0.03             # white acceleration noise density, m^2/s^3
  gate_chi2: 16.266               # measurement gate (chi-square, 3 dof)
  view_gate_chi2: 28              # per-camera model: gate per camera (chi-square, 2 dof)
  max_silence_ms: 100             # drop a trajectory this long without a measurement
  init_speed_min: 2               # m/s, plausible speeds for a two-point start
  init_speed_max: 20
  min_approach_speed: 0.5         # m/s toward the board for a hit prediction
  measurement_floor_m: 0.01       # sigma added to every triangulated position
  tip_lead_m: 0.14                # the tip leads the tracked flight by this much
  # Per-camera models (docs/estimator.md): the per-camera model's process noise and the floor each
  # trajectory learns from its innovations (starting at measurement_floor_m); per-camera-swing
  # starts its trajectories with these too.
  view_accel_noise_q: 0.002       # white acceleration noise density, m^2/s^3
  floor_adapt_gain: 0.2           # weight of each view's innovation in the learnt floor
  floor_settle_steps: 3           # measurements before the floor is learnt
  floor_min_m: 0.0005             # the learnt floor stays within [min, max], m
  floor_max_m: 0.05
  tip_wobble_ratio: 0.65          # tip swing per unit of flight swing (the other way)
  # model per-camera-swing only (docs/estimator.md section 11): the centre of mass is tracked and
  # the flight's swing across its path is a damped oscillation in the state, one filter per
  # frequency hypothesis.
  swing_start_measurements: 3     # a trajectory is per-camera until it has this many
  swing_start_velocity_sigma: 0.5 # and its velocity sigma (m/s per axis) is at most this
  swing_hypotheses: 7             # frequencies spread evenly over [f_min, f_max]
  swing_f_min_hz: 8
  swing_f_max_hz: 20
  swing_decay: 3.3                # the swing's decay rate, 1/s
  swing_sigma_m: 0.01             # the swing's sigma per direction when the bank starts
  swing_path_q: 0.00003           # the centre of mass' white acceleration noise, m^2/s^3
  swing_noise_per_power: 0.0005   # the swing's noise = this x omega^3 x its learnt power
  swing_power_gain: 0.2           # weight of each view in the learnt swing power
  swing_q: 0.5                    # the swing's noise when swing_noise_per_power is 0, m^2/s^3
  swing_floor_m: 0.002            # the learnt floor's start, m
  swing_floor_gain: 0.1           # weight of each view's innovation in the learnt floor
  swing_floor_min_m: 0.0001       # the learnt floor's lower bound (upper: floor_max_m)
  swing_variance_prior_dof: 4     # pseudo dof shrinking the a-posteriori variance factor toward 1
  swing_variance_factor_min: 0.1  # the factor scaling the hit covariance stays within [min, max]
  swing_variance_factor_max: 10
  # models per-camera-swing and per-camera-com: the dart's levers about its centre of mass.
  com_to_flight_m: 0.085          # the flight centre (what is detected) behind the centre of mass
  com_to_tip_m: 0.055             # the tip ahead of the centre of mass
  # model per-camera-com only (docs/estimator.md section 10): the dart's axis from the blobs'
  # image axes.
  axis_prior_rad: 0.1             # the axis' starting sigma about the flight direction (per axis)
  axis_prior_min_rad: 0.02        # the learnt wobble stays within [min, max], rad
  axis_prior_max_rad: 0.6
  wobble_adapt_gain: 0.4          # weight of each step's axis in the learnt wobble
  image_axis_sigma_min_rad: 0     # smallest sigma of a detection's image axis

# The capture thread (one per camera).
capture:
  priority: 80
  cpus: []

# Prediction-driven partial readout.
roi:
  enabled: true
  width: 128                      # fixed window size, px: even, 16..4096
  height: 128
  sigma_scale: 3                  # the window holds the prediction's n-sigma ellipse
  margin_px: 8                    # plus the dart's projected half length plus this
  lost_after_frames: 2            # windowed frames without a candidate -> full frame

# Stereo pairing of the two cameras' frames of one trigger.
pairing:
  max_wait_ms: 15                 # wait this long for a missing partner, then go on
  spin_ms: 0.3                    # poll for the partner this long before sleeping

# Shared-memory transport of the frames.
shm:
  pool_slots: 16                  # frame slots per camera segment (4..1024)
  prefix: /dartcatch              # segments <prefix>-cam<N>
