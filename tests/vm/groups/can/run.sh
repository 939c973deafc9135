#!/bin/sh
# The can group, inside the VM: the SocketCAN driver tests (vm_can_test, GoogleTest) and a
# simulated cell run with the appliance and the robot simulator as two processes on vcan0.
# Programs by full path: busybox's shell prefers its own applets to same-named programs.
# Prints one "DCVM RESULT <name> PASS|FAIL" line per test for init and the host script.
export DCVM_SRC=/dc/src
result() { echo "DCVM RESULT $1 $2"; }

# 1. Driver tests. Each creates and removes the vcan interfaces it needs.
# timeout: a hung test fails here instead of running into the host's VM time-out.
{ timeout 300 vm_can_test --gtest_filter="$DCVM_FILTER" 2>&1; echo "$?" > /tmp/gtest.rc; } | tee /tmp/gtest.log
sed -n 's/^\[       OK \] \([A-Za-z0-9_./]*\) .*/DCVM RESULT \1 PASS/p
        s/^\[  FAILED  \] \([A-Za-z0-9_./]*\) (.*/DCVM RESULT \1 FAIL/p' /tmp/gtest.log
if [ "$(cat /tmp/gtest.rc)" != 0 ] && ! grep -q '^\[  FAILED  \]' /tmp/gtest.log; then
  result vm_can_test.exit-$(cat /tmp/gtest.rc) FAIL  # crashed before reporting
fi

# 2. The simulated cell: appliance and robot simulator talk only over vcan0.
case "$DCVM_FILTER" in
  '*'|*Cell*) ;;
  *) exit 0 ;;
esac
/usr/bin/ip link add dev vcan0 type vcan && /usr/bin/ip link set vcan0 up || { result VmCanCell.vcan0 FAIL; exit 0; }
# Let the robot simulator's 1 MiB receive buffer take effect (the default cap is 208 KiB): under
# emulation it can go unscheduled for seconds, and the kernel drops what does not fit (its
# catch report counts such drops).
echo 4194304 > /proc/sys/net/core/rmem_max
/usr/bin/candump -L vcan0,120:7FF,121:7FF,140:7FF > /tmp/cell-candump.log 2>&1 &
dump=$!
timeout 180 dartcatch robot-sim --config cell.yaml --wait 120 --period-ms 4 > /tmp/robot.log 2>&1 &
robot=$!
# The latency profiler, a third process: waits for the appliance's segments, reads them
# read-only while it runs and ends when it stops (docs/latency.md).
timeout 180 dartcatch latency --wait 120 --interval 2 --json /tmp/latency.json > /tmp/latency.log 2>&1 &
profiler=$!
timeout 120 dartcatch run --config cell.yaml --summary-json /tmp/summary.json > /tmp/run.log 2>&1
run_rc=$?
wait "$robot"
robot_rc=$?
wait "$profiler"
profiler_rc=$?
kill "$dump" 2>/dev/null
echo "--- dartcatch run (appliance) ---"
cat /tmp/run.log
echo "--- dartcatch robot-sim ---"
cat /tmp/robot.log
echo "--- candump vcan0: the setpoint frames (up to 40), the first heartbeats and robot status frames, counts ---"
grep ' 120#' /tmp/cell-candump.log | head -n 40
grep -m 2 ' 121#' /tmp/cell-candump.log
grep -m 2 ' 140#' /tmp/cell-candump.log
echo "kernel counters (a dropped frame would show here):"
/usr/bin/ip -s link show vcan0
echo "softnet_stat (hex: processed, dropped, ...): $(cut -d' ' -f1-2 /proc/net/softnet_stat | tr '\n' ';')"
echo "candump: $(grep -c ' 120#' /tmp/cell-candump.log) setpoint, $(grep -c ' 121#' /tmp/cell-candump.log) heartbeat, $(grep -c ' 140#' /tmp/cell-candump.log) robot status frames"
[ "$run_rc" = 0 ] && result VmCanCell.ApplianceRunEnds PASS || result VmCanCell.ApplianceRunEnds FAIL
if [ "$robot_rc" = 0 ] && grep -q '^robot-sim: catch report: ' /tmp/robot.log; then
  result VmCanCell.RobotSimulatorReportsCatches PASS
else
  result VmCanCell.RobotSimulatorReportsCatches FAIL
fi
# Both directions crossed the bus: the robot saw heartbeats, the appliance robot status frames.
hb="$(sed -n 's/^robot-sim: catch report: .* \([0-9]*\) heartbeats.*/\1/p' /tmp/robot.log)"
rs="$(sed -n 's/.* \([0-9]*\) robot status frames (0 rejected).*/\1/p' /tmp/run.log)"
if [ "${hb:-0}" -gt 0 ] && [ "${rs:-0}" -gt 0 ]; then
  result VmCanCell.HeartbeatsAndRobotStatusCrossTheBus PASS
else
  result VmCanCell.HeartbeatsAndRobotStatusCrossTheBus FAIL
fi
# Every setpoint frame the appliance sent reached the robot simulator intact and in sequence.
sent="$(sed -n 's/^CAN: \([0-9]*\) setpoint frames sent.*/\1/p' /tmp/run.log)"
got="$(sed -n 's/^robot-sim: catch report: .*setpoints: \([0-9]*\) received, 0 rejected, 0 missing.*/\1/p' /tmp/robot.log)"
if [ -n "$sent" ] && [ "$sent" = "$got" ]; then
  result VmCanCell.EverySetpointSentReachedTheRobot PASS
else
  result VmCanCell.EverySetpointSentReachedTheRobot FAIL
fi
# How many setpoints (and so catches) there are depends on how much CPU the emulated VM got:
# reported, not asserted.
if [ "${sent:-0}" = 0 ]; then
  echo "DCVM NOTE: the emulated cell made no setpoints this time (the VM was short of CPU: see the frame counts above)"
fi
if grep -q 'trigger -> CAN TX timestamp' /tmp/run.log; then
  echo "DCVM LATENCY $(grep 'trigger -> CAN TX timestamp' /tmp/run.log)"
fi

# 3. The profiler's CAN TX stages against the run summary. The profiler started before the
# appliance and read until it stopped (its since-start figures cover the whole run; the CAN TX
# ring holds 4096 records, far more than this run makes), so its trigger -> CAN TX count equals
# the number of setpoint frames the sink matched to a kernel TX stamp — the summary's
# trigger_to_can_tx count — and the maximum is the same stamp pair.
echo "--- dartcatch latency (final view) ---"
sed -n '/^dartcatch latency: /,$p' /tmp/latency.log | tail -n 30
summary_can="$(sed -n 's/.*"trigger_to_can_tx": {"median_us": [0-9.]*, "p99_us": [0-9.]*, "max_us": \([0-9.]*\), "count": \([0-9]*\)}.*/\2 \1/p' /tmp/summary.json)"
profiler_can="$(sed -n 's/.*"trigger_to_can_tx": {"window": {.*}, "since_start": {"count": \([0-9]*\), .*"max_us": \([0-9.]*\)}}.*/\1 \2/p' /tmp/latency.json)"
profiler_handed="$(sed -n 's/.*"setpoint_to_can_tx": {"window": {.*}, "since_start": {"count": \([0-9]*\), .*/\1/p' /tmp/latency.json)"
can_line="$(grep '"can": ' /tmp/latency.json)"
echo "DCVM NOTE: CAN TX stamps: run summary (count max_us) '$summary_can', profiler '$profiler_can', setpoint -> CAN TX count '$profiler_handed'; $can_line"
if [ "$profiler_rc" = 0 ] && grep -q '"stopped": true' /tmp/latency.json; then
  result VmCanCell.ProfilerFollowsTheApplianceToItsEnd PASS
else
  result VmCanCell.ProfilerFollowsTheApplianceToItsEnd FAIL
fi
# Nothing lost: no CAN TX record overwritten before it was read, every stamp matched.
if echo "$can_line" | grep -q '"active": true, "records": [0-9]*, "records_lost": 0, ' && echo "$can_line" | grep -q '"unmatched": 0}'; then
  result VmCanCell.ProfilerSeesTheCanTxRing PASS
else
  result VmCanCell.ProfilerSeesTheCanTxRing FAIL
fi
# Compared when the emulated cell sent setpoint frames (how many it makes depends on the CPU the
# VM gets, as above); then every frame was stamped (vcan stamps each one in send()), the
# profiler read a record for each, and its counts and maximum equal the summary's.
stamped="$(echo "$can_line" | sed -n 's/.*"records": \([0-9]*\), .*"sent": \([0-9]*\), "stamped": \([0-9]*\), .*/\1 \2 \3/p')"
if [ "${sent:-0}" = 0 ]; then
  echo "DCVM NOTE: the profiler's CAN TX stages were not compared: the emulated cell sent no setpoint frame this time"
elif [ -n "$summary_can" ] && [ "$summary_can" = "$profiler_can" ] && [ "${summary_can%% *}" -gt 0 ] \
     && [ "$profiler_handed" = "${summary_can%% *}" ] && [ "$stamped" = "${summary_can%% *} $sent ${summary_can%% *}" ]; then
  result VmCanCell.ProfilerCanTxStagesMatchTheRunSummary PASS
else
  result VmCanCell.ProfilerCanTxStagesMatchTheRunSummary FAIL
fi
