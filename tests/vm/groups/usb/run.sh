#!/bin/sh
# The usb group, inside the VM: the USB trigger controller's libusb driver against the
# FunctionFS emulator on dummy_hcd (vm_usb_test, GoogleTest; each test starts its own emulator).
# Prints one "DCVM RESULT <name> PASS|FAIL" line per test for init and the host script.
result() { echo "DCVM RESULT $1 $2"; }
mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config
echo "UDCs: $(ls /sys/class/udc)"
{ timeout 240 vm_usb_test --gtest_filter="$DCVM_FILTER" 2>&1; echo "$?" > /tmp/gtest.rc; } | tee /tmp/gtest.log
sed -n 's/^\[       OK \] \([A-Za-z0-9_./]*\) .*/DCVM RESULT \1 PASS/p
        s/^\[  FAILED  \] \([A-Za-z0-9_./]*\) (.*/DCVM RESULT \1 FAIL/p' /tmp/gtest.log
if [ "$(cat /tmp/gtest.rc)" != 0 ] && ! grep -q '^\[  FAILED  \]' /tmp/gtest.log; then
  result vm_usb_test.exit-$(cat /tmp/gtest.rc) FAIL  # crashed before reporting
fi

# 2. `dartcatch trigger` as a user runs it against the emulator (README, docs/trigger.md): list,
# then monitor 600 pulses at 200 Hz with the clock-sync fit shown, into a trigger log.
case "$DCVM_FILTER" in
  '*'|*Monitor*) ;;
  *) exit 0 ;;
esac
dartcatch-trigger-emulator --serial DCMON --clock-offset-ns 7000000000 --drift-ppm 200 > /tmp/emulator-monitor.log 2>&1 &
emulator=$!
listed=0
for i in $(seq 1 100); do
  if dartcatch trigger list > /tmp/trigger-list.log 2>&1 && grep -q 'serial DCMON' /tmp/trigger-list.log; then listed=1; break; fi
  usleep 100000
done
echo "--- dartcatch trigger list ---"
cat /tmp/trigger-list.log
timeout 90 dartcatch trigger monitor --source usb --serial DCMON --rate 200 --count 600 --log /tmp/usb-triggers.csv > /tmp/monitor.log 2>&1
monitor_rc=$?
kill "$emulator" 2>/dev/null
wait "$emulator"
echo "--- dartcatch trigger monitor --source usb ---"
cat /tmp/monitor.log
rows=$(($(wc -l < /tmp/usb-triggers.csv) - 1))
echo "trigger log: $rows events; first and last:"
sed -n '2p;$p' /tmp/usb-triggers.csv
# The whole log, for tests/data/trigger_logs (docs/trigger.md, "Trigger log").
echo "DCVM FILE usb-monitor-200hz.csv BEGIN"; cat /tmp/usb-triggers.csv; echo "DCVM FILE END"
[ "$listed" = 1 ] && result VmUsbMonitor.ListFindsTheEmulator PASS || result VmUsbMonitor.ListFindsTheEmulator FAIL
if [ "$monitor_rc" = 0 ] && grep -q '^trigger .*: 600 events in .* 0 out of order' /tmp/monitor.log && [ "$rows" = 600 ] &&
   grep -q 'clock sync converged' /tmp/monitor.log && grep -q ',usb,device-mapped$' /tmp/usb-triggers.csv; then
  result VmUsbMonitor.MonitorsSixHundredPulsesWithClockSync PASS
else
  result VmUsbMonitor.MonitorsSixHundredPulsesWithClockSync FAIL
fi
