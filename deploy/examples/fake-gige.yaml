# dartcatch run over the real GigE Vision path without cameras: two simulated GigE cameras
# (Aravis's GigE Vision simulator, in-process) on 127.0.0.1 and 127.0.0.2 inside a private
# network namespace, serving the simulated scene; the cell's trigger line drives their Line0.
# The Aravis driver opens, configures and streams from them as from real cameras.
#
#   dartcatch run --config deploy/examples/fake-gige.yaml --duration 60
#
# Needs root (or unprivileged user namespaces) for the private network namespace.
# docs/cameras.md, "dartcatch run on GigE cameras".

cameras: aravis-fake
duration_s: 60

aravis:
  trigger_source: "Line0"
  clock: "host_realtime"          # the simulators stamp frames with the host's wall clock, as a PTP-locked camera
  packet_size: 8000

# The simulator notices AcquisitionStart up to 100 ms late, so every change of the window size
# (full frame <-> ROI, a stop/start) would cost ~10 frames: detect on full frames.
roi:
  enabled: false
