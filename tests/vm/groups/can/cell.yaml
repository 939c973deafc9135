# The simulated cell over vcan0 inside the test VM: `dartcatch run` (appliance, setpoints: can)
# and `dartcatch robot-sim` (the robot) read this same file. Slower than the defaults because
# the VM's two CPUs are emulated (TCG); real-time priorities and polling off, so no thread can
# starve the others of the little CPU there is.
duration_s: 7
status_interval_s: 2
setpoints: can
sim:
  fps: 15
  gap_between_throws_s: 0.8
  sensor_thread:
    priority: 0
pairing:
  max_wait_ms: 400                # emulated: a frame's partner can be this late
tracker:
  priority: 0
  max_silence_ms: 400
can:
  interface: vcan0
  thread:
    priority: 0
robot:
  thread:
    priority: 0
detector:
  workers: 1
  priority: 0
  wake_ahead_ms: 0                # sleep between frames: polling would eat the emulated CPU
capture:
  priority: 0
